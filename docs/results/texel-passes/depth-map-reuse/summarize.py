#!/usr/bin/env python3
"""Camera-only frames (1-20) of each bench vrlm run under ROOT/<scene>/<config>/:
GI time, marking and its share, depth maps drawn per frame; the ratios to Cloud Baking.
Usage: summarize.py ROOT"""
import csv, json, os, sys

root = sys.argv[1]
for scene in sorted(os.listdir(root)):
    if not os.path.isdir(os.path.join(root, scene)):
        continue
    for config in sorted(os.listdir(os.path.join(root, scene))):
        d = os.path.join(root, scene, config)
        rows = list(csv.DictReader(open(os.path.join(d, 'frames_vrlm.csv'))))
        res = json.load(open(os.path.join(d, 'results.json')))
        cam = [r for r in rows if 1 <= int(r['frame']) <= 20]
        mean = lambda k: sum(float(r.get(k) or 0) for r in cam) / len(cam)
        frame, mark = mean('gi_gpu_ms'), mean('mark_gpu_ms')
        maps = f"{mean('depth_maps'):.2f}" if 'depth_maps' in rows[0] else '3 (not counted)'
        print(f"{scene:10s} {config:10s} camera frame {frame:6.1f} ms, marking {mark:5.1f} ms ({100 * mark / frame:4.1f} %), "
              f"depth maps {maps}; ratios camera {res['ratios']['camera_only']:.3f}, light {res['ratios']['light_change']:.3f}")

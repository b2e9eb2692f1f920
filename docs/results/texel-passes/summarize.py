#!/usr/bin/env python3
"""Camera-only frames (1-20) of each bench vrlm run under ROOT/<scene>/<config>/:
GI time, marking and its share, depth maps drawn and texels visited per frame; the fill
frames' marking (those after the light change that tested no camera); the ratios to
Cloud Baking. Usage: summarize.py ROOT"""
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
        fill = [r for r in rows if r['strategy'] == 'fill' and int(r.get('depth_maps') or 0) == 0]
        mean = lambda rs, k: sum(float(r.get(k) or 0) for r in rs) / max(len(rs), 1)
        frame, mark = mean(cam, 'gi_gpu_ms'), mean(cam, 'mark_gpu_ms')
        maps = f"{mean(cam, 'depth_maps'):.2f}" if 'depth_maps' in rows[0] else '3 (not counted)'
        visited = f", visited {mean(cam, 'mark_visited'):.0f} of {res.get('valid_texels', rows[0]['marked'])}" \
            if 'mark_visited' in rows[0] else ''
        fill_text = f"; fill frames ({len(fill)}) marking {mean(fill, 'mark_gpu_ms'):.1f} ms" if fill else ''
        print(f"{scene:10s} {config:10s} camera frame {frame:6.1f} ms, marking {mark:5.1f} ms ({100 * mark / frame:4.1f} %), "
              f"depth maps {maps}{visited}{fill_text}; ratios camera {res['ratios']['camera_only']:.3f}, "
              f"light {res['ratios']['light_change']:.3f}")

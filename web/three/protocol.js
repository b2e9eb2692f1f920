// lightcast.v1 on the page's side (docs/protocol.md): frame header parsing
// with every check the document asks of a reader, and the client messages.
export const SUBPROTOCOL = 'lightcast.v1';
const HEADER = 36, MAGIC = 0x4c434631;

// Returns {key, frameNumber, serverTimeUs, poseTime, markedTexels, payload}
// or throws with the reason.
export function parseFrame(buf) {
  if (buf.byteLength < HEADER) throw new Error(`frame: ${buf.byteLength} bytes, shorter than a header`);
  const dv = new DataView(buf);
  if (dv.getUint32(0, false) !== MAGIC) throw new Error('frame: bad magic');
  const headerSize = dv.getUint16(4, true), flags = dv.getUint16(6, true);
  const payloadSize = dv.getUint32(32, true);
  if (headerSize < HEADER) throw new Error(`frame: header_size ${headerSize} < 36`);
  if (headerSize + payloadSize !== buf.byteLength || payloadSize === 0) throw new Error('frame: sizes do not add up');
  const payload = new Uint8Array(buf, headerSize, payloadSize);
  const startCode = (payload[0] === 0 && payload[1] === 0 && (payload[2] === 1 || (payload[2] === 0 && payload[3] === 1)));
  if (!startCode) throw new Error('frame: payload lacks an Annex-B start code');
  const poseTime = (flags & 2) ? dv.getFloat64(20, true) : 0;
  if (!Number.isFinite(poseTime)) throw new Error('frame: pose_time is not finite');
  return {
    key: (flags & 1) !== 0,
    frameNumber: dv.getUint32(8, true),
    serverTimeUs: Number(dv.getBigUint64(12, true)),
    poseTime,
    markedTexels: dv.getUint32(28, true),
    payload,
  };
}

const finite = (...xs) => xs.every(Number.isFinite);

export function cameraMessage(camera, quat, aspect, time, frameInterval) {
  if (!finite(...camera.position, ...quat, aspect, time, frameInterval)) return null;
  return JSON.stringify({
    type: 'camera', v: 1, position: camera.position, orientation: quat,
    fov_y_deg: (camera.yfov * 180) / Math.PI, aspect: Math.min(Math.max(aspect, 1e-3), 20),
    time: Math.max(time, 0), frame_interval: Math.max(frameInterval, 0),
  });
}

export function statsMessage(s) {
  return JSON.stringify({ type: 'stats', v: 1, fps: s.fps, decoded_frames: s.decoded, dropped_frames: s.dropped,
                          last_frame_age_ms: s.ageMs, extra: { decoder: 'webcodecs' } });
}

export function lightChangeMessage(token, index, props) {
  return JSON.stringify({ type: 'light', v: 1, token, op: 'change', index, ...props });
}

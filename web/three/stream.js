// The lightmap stream: a lightcast.v1 WebSocket that reconnects with back-off
// (1 s doubling to 10 s), and a WebCodecs H.264 decoder (software, low
// latency) that starts at a key frame and drops frames after a gap. While the
// socket is down the last decoded lightmap stays in use.
import { SUBPROTOCOL, parseFrame } from './protocol.js';

export class LightmapStream {
  // handlers: onHello(hello), onFrame(videoFrame, header, hello), onLights(list),
  // onStats(stats), onError(message), onState(text). onFrame returns true to
  // keep the VideoFrame (it then closes it itself, e.g. after an upload that
  // happens at the next render); otherwise it is closed on return.
  constructor(url, handlers) {
    this.url = url;
    this.h = handlers;
    this.state = 'connecting';
    this.backoff = 1000;
    this.decoded = 0;
    this.dropped = 0;
    this.received = 0;
    this.reconnects = 0;
    this.bytes = [];          // [time ms, bytes] over the last seconds, for the bitrate
    this.lastFrameAt = 0;     // performance.now() of the last decoded frame
    this.closed = false;
    this.connect();
  }

  setState(s) {
    this.state = s;
    this.h.onState?.(s);
  }

  connect() {
    this.setState(this.reconnects ? 'reconnecting' : 'connecting');
    let ws;
    try {
      ws = new WebSocket(this.url, SUBPROTOCOL);
    } catch (e) {
      this.scheduleReconnect(`cannot open: ${e.message}`);
      return;
    }
    ws.binaryType = 'arraybuffer';
    this.ws = ws;
    this.hello = null;
    ws.onopen = () => this.setState('connected, waiting for hello');
    ws.onmessage = (e) => (typeof e.data === 'string' ? this.onText(e.data) : this.onBinary(e.data));
    ws.onclose = (e) => {
      if (this.ws !== ws || this.closed) return;
      this.closeDecoder();
      this.scheduleReconnect(`closed (${e.code}${e.reason ? ': ' + e.reason : ''})`);
    };
    ws.onerror = () => {};   // onclose follows and says what happened
  }

  // Stops for good: no reconnect (the last lightmap stays where it was drawn).
  close() {
    this.closed = true;
    clearTimeout(this.timer);
    this.closeDecoder();
    if (this.ws) this.ws.close(1000, 'client closed');
    this.setState('closed');
  }

  scheduleReconnect(why) {
    if (this.closed) return;
    const wait = this.backoff;
    this.backoff = Math.min(this.backoff * 2, 10000);
    this.reconnects++;
    this.setState(`${why}; reconnecting in ${(wait / 1000).toFixed(0)} s (showing the last lightmap)`);
    clearTimeout(this.timer);
    this.timer = setTimeout(() => this.connect(), wait);
  }

  send(text) {
    if (text && this.ws && this.ws.readyState === WebSocket.OPEN && this.hello) this.ws.send(text);
  }

  onText(text) {
    let m;
    try {
      m = JSON.parse(text);
    } catch {
      return;
    }
    if (m.type === 'hello') {
      if (m.version !== 1) {
        this.h.onError?.(`server speaks protocol version ${m.version}, this page 1`);
        this.ws.close(1002, 'unsupported version');
        return;
      }
      if (m.tone_curve?.type !== 'log1p') {
        this.h.onError?.(`unknown tone curve '${m.tone_curve?.type}': mismatched server and page`);
        this.ws.close(1002, 'unknown tone curve');
        return;
      }
      this.hello = m;
      this.backoff = 1000;
      this.openDecoder();
      this.setState(this.reconnects ? 'connected (resyncing from a key frame)' : 'connected');
      this.h.onHello?.(m);
    } else if (m.type === 'lights') {
      this.h.onLights?.(m.lights);
    } else if (m.type === 'stats') {
      this.h.onStats?.(m);
    } else if (m.type === 'error') {
      this.h.onError?.(`${m.code}: ${m.message}`);
    } else if (m.type === 'ping') {
      this.send(JSON.stringify({ type: 'pong', v: 1, id: m.id, time: m.time, peer_time: performance.now() / 1000 }));
    }
  }

  openDecoder() {
    this.closeDecoder();
    this.needKey = true;
    this.expected = null;
    this.decoder = new VideoDecoder({
      output: (frame) => {
        this.decoded++;
        this.lastFrameAt = performance.now();
        const header = this.pending.shift();
        if (this.state.startsWith('connected (resyncing')) this.setState('connected');
        let kept = false;
        try {
          kept = this.h.onFrame?.(frame, header, this.hello) === true;
        } finally {
          if (!kept) frame.close();
        }
      },
      error: (e) => {
        this.h.onError?.(`decoder: ${e.message}`);
        this.openDecoder();   // start again at the next key frame
      },
    });
    this.pending = [];
    this.decoder.configure({ codec: this.hello.codec, hardwareAcceleration: 'prefer-software', optimizeForLatency: true });
  }

  closeDecoder() {
    if (this.decoder && this.decoder.state !== 'closed') this.decoder.close();
    this.decoder = null;
  }

  onBinary(buf) {
    if (!this.hello || !this.decoder) return;
    this.received++;
    const now = performance.now();
    this.bytes.push([now, buf.byteLength]);
    while (this.bytes.length && this.bytes[0][0] < now - 2000) this.bytes.shift();
    let f;
    try {
      f = parseFrame(buf);
    } catch (e) {
      this.dropped++;
      this.h.onError?.(e.message);
      return;
    }
    // A gap before a delta frame: frames were skipped, wait for a key frame.
    if (this.expected !== null && f.frameNumber !== this.expected && !f.key) this.needKey = true;
    this.expected = (f.frameNumber + 1) >>> 0;
    if (this.needKey && !f.key) {
      this.dropped++;
      return;
    }
    this.needKey = false;
    this.pending.push(f);
    this.decoder.decode(new EncodedVideoChunk({ type: f.key ? 'key' : 'delta', timestamp: f.serverTimeUs, data: f.payload }));
  }

  bitrateKbps() {
    if (this.bytes.length < 2) return 0;
    const span = Math.max(performance.now() - this.bytes[0][0], 500);
    return (this.bytes.reduce((s, [, b]) => s + b, 0) * 8) / span;   // bits per ms = kbit/s
  }
}

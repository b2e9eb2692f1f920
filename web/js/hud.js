// The heads-up display: FPS, lightmap age, bitrate, connection state, marked
// texels, and a small authoring form for light edits (needs the server's token).
export class Hud {
  constructor(root) {
    this.root = root;
    this.text = root.querySelector('#hud-text');
    this.errors = root.querySelector('#hud-errors');
    this.lastErrors = [];
  }

  update(s) {
    this.text.textContent = [
      `${s.fps.toFixed(1)} FPS   ${s.width}x${s.height}   camera: ${s.mode} (F toggles)`,
      `connection: ${s.state}`,
      `lightmap: ${s.lightmapSize ? `${s.lightmapSize}² ` : ''}age ${s.ageMs === null ? '—' : `${s.ageMs.toFixed(0)} ms`}, ` +
        `${s.decoded} decoded, ${s.dropped} dropped, ${s.kbps.toFixed(0)} kbit/s`,
      `server: ${s.server ? `${s.server.clients} client(s), ${s.server.marked_texels} texels marked, ${s.server.fps.toFixed(1)} frames/s` : '—'}`,
      `GI ${s.gi ? 'on' : 'off'} (G toggles; L shows the lightmap)`,
    ].join('\n');
  }

  error(message) {
    this.lastErrors = [message, ...this.lastErrors].slice(0, 3);
    this.errors.textContent = this.lastErrors.join('\n');
  }
}

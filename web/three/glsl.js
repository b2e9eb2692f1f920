// GLSL from a lightcast server's /shaders/ (the repository's shaders/ folder)
// with #include "path" (relative to that folder) expanded as the native
// loader does, so every client compiles the same shaders/common/ sources.
export class GlslLibrary {
  // base: the URL of the server's shaders/ folder (ends with '/').
  constructor(base) {
    this.base = base;
    this.cache = new Map();
  }

  source(path) {
    if (!this.cache.has(path)) {
      this.cache.set(path, fetch(new URL(path, this.base)).then(async (r) => {
        if (!r.ok) throw new Error(`shader ${path}: HTTP ${r.status} from ${this.base}`);
        return r.text();
      }));
    }
    return this.cache.get(path);
  }

  // The text of `path` with its includes expanded (each file once per chain).
  async expand(path, stack = []) {
    if (stack.includes(path)) throw new Error(`shader ${path}: recursive #include (${stack.join(' -> ')})`);
    const lines = (await this.source(path)).split('\n');
    const out = [];
    for (const line of lines) {
      const m = line.match(/^\s*#include\s+"([^"]+)"/);
      out.push(m ? await this.expand(m[1], [...stack, path]) : line);
    }
    return out.join('\n');
  }
}

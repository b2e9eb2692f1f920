// Starts a real `lightcast serve` for the browser tests and tools, on a free
// port (or a given one), and resolves once it printed its URL.
import { spawn } from 'node:child_process';

export function startServer(binary, args, { port = 0, timeout = 120000 } = {}) {
  return new Promise((resolve, reject) => {
    const child = spawn(binary, ['serve', '--port', String(port), ...args], {
      env: { ...process.env, EGL_PLATFORM: process.env.EGL_PLATFORM || 'surfaceless' },
      stdio: ['ignore', 'pipe', 'pipe'],
    });
    let out = '', done = false;
    const timer = setTimeout(() => { if (!done) { child.kill('SIGKILL'); reject(new Error(`server did not start in ${timeout} ms:\n${out}`)); } }, timeout);
    const onData = (d) => {
      out += d;
      const m = out.match(/serving .* on (https?:\/\/[0-9.]+:(\d+)\/)/);
      if (m && !done) {
        done = true;
        clearTimeout(timer);
        resolve({
          url: m[1], port: Number(m[2]), child, log: () => out,
          stop: () => new Promise((r) => { if (child.exitCode !== null) return r(child.exitCode); child.once('exit', r); child.kill('SIGTERM'); }),
        });
      }
    };
    child.stdout.on('data', onData);
    child.stderr.on('data', onData);
    child.on('exit', (code) => { if (!done) { done = true; clearTimeout(timer); reject(new Error(`server exited with ${code}:\n${out}`)); } });
  });
}

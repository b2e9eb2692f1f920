// Headless Debian chromium through playwright-core, with the flags that work
// on a machine without a GPU (../../../shared/BROWSER.md): WebGL2 on
// SwiftShader, WebCodecs software H.264.
import { chromium } from 'playwright-core';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';

export async function launch({ width = 640, height = 480 } = {}) {
  const profile = mkdtempSync(join(tmpdir(), 'lightcast-chromium-'));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: process.env.LIGHTCAST_CHROMIUM || '/usr/bin/chromium',
    headless: true,
    viewport: { width, height },
    ignoreHTTPSErrors: true,   // the TLS test's self-signed certificate
    args: ['--no-sandbox', '--disable-gpu', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--use-gl=angle',
           '--disable-background-networking', '--disable-component-update', '--disable-sync', '--no-first-run',
           '--disable-quic', '--autoplay-policy=no-user-gesture-required'],
  });
  const page = context.pages()[0] || (await context.newPage());
  const console_ = [];
  page.on('console', (m) => console_.push({ type: m.type(), text: m.text() }));
  page.on('pageerror', (e) => console_.push({ type: 'error', text: `page error: ${e.message}` }));
  return {
    page,
    console: console_,
    // Another tab of the same browser (its console messages go to the same list).
    async newPage() {
      const p = await context.newPage();
      p.on('console', (m) => console_.push({ type: m.type(), text: m.text() }));
      p.on('pageerror', (e) => console_.push({ type: 'error', text: `page error: ${e.message}` }));
      return p;
    },
    async close() {
      await context.close();
      rmSync(profile, { recursive: true, force: true });
    },
  };
}

export async function waitFor(page, predicate, { timeout = 60000, what = 'condition', arg } = {}) {
  const start = Date.now();
  for (;;) {
    const value = await page.evaluate(predicate, arg);
    if (value) return value;
    if (Date.now() - start > timeout) {
      const status = await page.evaluate(() => window.lightcast?.status?.()).catch(() => null);
      throw new Error(`timed out after ${timeout} ms waiting for ${what}; page status ${JSON.stringify(status)}`);
    }
    await new Promise((r) => setTimeout(r, 200));
  }
}

// Opens a report.html in Debian's headless Chromium (driven by playwright-core, which brings no
// browser of its own) and writes what it saw to OUT/browse.json, for the tests
// (tests/test_pictures_html.cpp) to check against report.json:
//   node tools/viewer/test/browse.mjs PAGE OUT [--below] [--click NAME] [--pip N] [--play]
// It records every console message, page error and request the page made (a self-contained
// page makes none), the page's dataset once the viewer is ready, a screenshot of the view
// (OUT/view.png), with --below one from below the scene (its "below" button; OUT/view-below.png), with --click the result of clicking NAME (a feature or target) where the
// viewer says it is seen (OUT/view-click.png), with --pip N that of choosing PIP N, with
// --play whether the sequence plays. Exit 0 once the page was read (whatever it showed), 2 on
// bad arguments, 3 when the browser could not be started or the page not opened.
import { writeFileSync } from 'node:fs';
import { resolve } from 'node:path';
import { pathToFileURL } from 'node:url';
import { chromium } from 'playwright-core';

const args = process.argv.slice(2);
if (args.length < 2) {
  console.error('usage: browse.mjs PAGE OUT [--below] [--click NAME] [--pip N] [--play]');
  process.exit(2);
}
const [page, out] = args;
const option = (name) => {
  const k = args.indexOf(name);
  return k >= 0 ? args[k + 1] : undefined;
};
const executablePath = process.env.VANTAGE_CHROMIUM || '/usr/bin/chromium';

const result = { console: [], errors: [], requests: [] };
const save = () => writeFileSync(resolve(out, 'browse.json'), JSON.stringify(result, null, 1));
let browser;
try {
  browser = await chromium.launch({
    executablePath,
    headless: true,
    // WebGL through SwiftShader (no GPU here); no background traffic on a closed network.
    args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--no-first-run', '--disable-quic',
      '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
} catch (e) {
  console.error(`browse.mjs: could not start ${executablePath}: ${e.message}`);
  process.exit(3);
}
try {
  const context = await browser.newContext({ viewport: { width: 1280, height: 1000 } });
  const tab = await context.newPage();
  tab.on('console', (m) => result.console.push({ type: m.type(), text: m.text() }));
  tab.on('pageerror', (e) => result.errors.push(String(e && e.message ? e.message : e)));
  tab.on('request', (r) => {
    if (!/^(data|blob):/.test(r.url()) && r.url() !== pathToFileURL(resolve(page)).href) result.requests.push(r.url());
  });
  await tab.goto(pathToFileURL(resolve(page)).href, { waitUntil: 'load' });
  await tab.waitForFunction(() => document.body.dataset.viewer !== undefined, null, { timeout: 60000 }).catch(() => {});
  const dataset = async () => tab.evaluate(() => ({ ...document.body.dataset }));
  result.dataset = await dataset();
  result.webgl = await tab.evaluate(() => {
    const c = document.createElement('canvas').getContext('webgl2');
    if (!c) return null;
    const ext = c.getExtension('WEBGL_debug_renderer_info');
    return ext ? c.getParameter(ext.UNMASKED_RENDERER_WEBGL) : c.getParameter(c.RENDERER);
  });
  const canvas = tab.locator('#vantage-view canvas');
  if ((await canvas.count()) === 1) {
    await canvas.scrollIntoViewIfNeeded();
    await canvas.screenshot({ path: resolve(out, 'view.png') });
    result.screenshot = 'view.png';
  }
  if (result.dataset.viewer === 'ready') {
    if (args.includes('--below')) {
      await tab.click('button[data-view="below"]');
      await canvas.screenshot({ path: resolve(out, 'view-below.png') });
      await tab.click('button[data-view="corner"]');
    }
    const pip = option('--pip');
    if (pip !== undefined) {
      await tab.selectOption('#vantage-pip', pip);
      result.pip = await dataset();
      await canvas.screenshot({ path: resolve(out, 'view-pip.png') });
    }
    const click = option('--click');
    if (click !== undefined) {
      const at = await tab.evaluate((name) => window.vantageViewer.whereIs(name), click);
      result.click = { name: click, at };
      if (at) {
        await tab.mouse.click(at.x, at.y);
        result.click.dataset = await dataset();
        await canvas.screenshot({ path: resolve(out, 'view-click.png') });
      }
    }
    if (args.includes('--play')) {
      await tab.click('#vantage-play');
      await tab.waitForFunction(() => Number(document.body.dataset.move || 0) >= 3, null, { timeout: 30000 }).catch(() => {});
      result.play = await dataset();
    }
  }
} catch (e) {
  result.failure = String(e && e.message ? e.message : e);
} finally {
  await browser.close();
}
save();

// Takes the picture of flow.json in Node-RED's editor for docs/home-automation.md:
//   node examples/node-red/screenshot.mjs http://127.0.0.1:PORT docs/node-red-flow.png
// (screenshot.sh starts Node-RED with the flow first.) Uses playwright-core and Debian's
// Chromium, as the dashboard's browser test does.
import { chromium } from 'playwright-core';

const [url, out] = process.argv.slice(2);
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  args: ['--no-sandbox'],
});
const page = await browser.newPage({ viewport: { width: 1400, height: 720 } });
await page.goto(url);
await page.waitForSelector('.red-ui-flow-node-group', { timeout: 30000 });
// Without the palette and the sidebar, so the whole flow fits.
await page.evaluate(() => {
  RED.menu.setSelected('menu-item-palette', false);
  RED.menu.setSelected('menu-item-sidebar', false);
});
await page.waitForTimeout(2500);  // node status texts after the first poll
// Only the workspace, without the palette and the sidebar.
const workspace = await page.$('#red-ui-workspace-chart');
await workspace.screenshot({ path: out });
await browser.close();
console.log(`wrote ${out}`);

// Renders a Vega-Lite spec headless with the pinned vega-lite and vega (no
// browser) for the spec tests: the scenegraph items of each data mark type
// (a line or an area counts once when it has items) and the SVG.
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

const modules = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../../../web/node_modules');
const vl = await import(pathToFileURL(path.join(modules, 'vega-lite/build/index.js')).href);
const vega = await import(pathToFileURL(path.join(modules, 'vega/build/vega.module.js')).href);

export async function renderMarks(spec) {
  const s = { ...spec, width: 500 }; // "container" needs a page
  const { spec: vg } = vl.compile(s);
  const view = new vega.View(vega.parse(vg), { renderer: 'none' });
  await view.runAsync();
  const counts = {};
  const walk = (node) => {
    if (!node) return;
    if (node.marktype && node.role === 'mark') {
      counts[node.marktype] = (counts[node.marktype] || 0) + (node.marktype === 'line' || node.marktype === 'area' ? (node.items.length ? 1 : 0) : node.items.length);
    }
    for (const item of node.items || []) walk(item);
  };
  walk(view.scenegraph().root);
  const svg = await view.toSVG();
  view.finalize();
  return { counts, svg };
}

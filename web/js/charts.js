// The chart library and nothing else: Vega-Lite specs in, SVG charts with SVG/PNG
// export buttons out. vega, vega-lite and vega-embed are loaded by index.html from
// /node_modules (served by platoonlab itself; no CDN) and found as globals.

import { slug } from './downloads.js';

function embedFn() {
  const fn = globalThis.vegaEmbed;
  if (typeof fn !== 'function') throw new Error('The chart library (vega-embed) did not load: run "npm ci" in web/.');
  return fn;
}

export function download(filename, blobOrUrl) {
  const a = document.createElement('a');
  const url = typeof blobOrUrl === 'string' ? blobOrUrl : URL.createObjectURL(blobOrUrl);
  a.href = url;
  a.download = filename;
  a.rel = 'noopener';
  document.body.append(a);
  a.click();
  a.remove();
  if (typeof blobOrUrl !== 'string') setTimeout(() => URL.revokeObjectURL(url), 10000);
}

function button(text, label, onClick) {
  const b = document.createElement('button');
  b.type = 'button';
  b.className = 'small';
  b.textContent = text;
  b.setAttribute('aria-label', label);
  b.addEventListener('click', onClick);
  return b;
}

// A figure slot: <figure class="chart" data-chart=name> with a toolbar and a canvas.
// `update(spec)` re-renders only when the spec changed (polling calls it often).
export class ChartSlot {
  constructor(parent, name, { onError } = {}) {
    this.name = name;
    this.onError = onError || ((e) => console.warn(e));
    this.figure = document.createElement('figure');
    this.figure.className = 'chart';
    this.figure.dataset.chart = name;
    this.canvas = document.createElement('div');
    this.canvas.className = 'chart-canvas';
    const bar = document.createElement('div');
    bar.className = 'chart-tools';
    bar.append(
      button('SVG', `Download ${name} as SVG`, () => this.exportAs('svg')),
      button('PNG', `Download ${name} as PNG`, () => this.exportAs('png')),
    );
    this.empty = document.createElement('p');
    this.empty.className = 'chart-empty';
    this.empty.hidden = true;
    this.figure.append(bar, this.canvas, this.empty);
    parent.append(this.figure);
    this.result = null;
    this.specText = null;
    this.pending = Promise.resolve();
  }

  // Renders the spec; `emptyText` is shown instead when the data has no rows.
  update(spec, { emptyText } = {}) {
    const text = JSON.stringify(spec);
    if (text === this.specText) return this.pending;
    this.specText = text;
    this.pending = this.pending.then(async () => {
      try {
        const embed = embedFn();
        const old = this.result;
        const result = await embed(this.canvas, spec, { renderer: 'svg', actions: false, tooltip: true });
        if (old && old !== result) old.finalize?.();
        this.result = result;
        const svg = this.canvas.querySelector('svg');
        if (svg) {
          svg.setAttribute('role', 'img');
          if (spec.description) svg.setAttribute('aria-label', spec.description);
        }
        const rows = countRows(spec);
        this.empty.hidden = !(rows === 0 && emptyText);
        this.empty.textContent = emptyText || '';
        this.figure.dataset.rendered = 'true';
      } catch (e) {
        this.figure.dataset.rendered = 'error';
        this.onError(e);
      }
    });
    return this.pending;
  }

  async exportAs(kind) {
    if (!this.result) return;
    const title = typeof this.result.spec?.title === 'string' ? this.result.spec.title : this.name;
    const file = `${slug(this.fileStem || title)}.${kind}`;
    try {
      if (kind === 'svg') {
        const svg = await this.result.view.toSVG();
        download(file, new Blob([svg], { type: 'image/svg+xml' }));
      } else {
        download(file, await this.result.view.toImageURL('png', 2));
      }
    } catch (e) {
      this.onError(e);
    }
  }

  destroy() {
    this.result?.finalize?.();
    this.result = null;
    this.figure.remove();
  }
}

function countRows(spec) {
  let n = 0;
  const visit = (s) => {
    if (!s) return;
    if (s.data && Array.isArray(s.data.values)) n += s.data.values.length;
    for (const l of s.layer || []) visit(l);
  };
  visit(spec);
  return n;
}

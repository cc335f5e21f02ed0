// What every Vega-Lite spec of the dashboard shares: the schema, the colour
// palettes and the base of a spec (title, description, size, config).

// Okabe & Ito's colour-blind-safe palette, yellow last (weak on white).
export const OKABE_ITO = ['#0072B2', '#D55E00', '#009E73', '#CC79A7', '#E69F00', '#56B4E9', '#000000', '#F0E442'];
export const TYPE_COLORS = { leader: '#000000', HV: '#D55E00', ICV: '#0072B2' };
const VL_SCHEMA = 'https://vega.github.io/schema/vega-lite/v6.json';

const baseConfig = {
  background: null,
  font: 'system-ui, sans-serif',
  range: { category: OKABE_ITO },
  axis: { labelFontSize: 11, titleFontSize: 12 },
  legend: { labelFontSize: 11, titleFontSize: 12, labelLimit: 280 },
  view: { stroke: '#ccc' },
};

// Title and description (the SVG's aria-label), full container width, the palette.
export function base(title, description) {
  return {
    $schema: VL_SCHEMA,
    title,
    description,
    width: 'container',
    height: 260,
    autosize: { type: 'fit-x', contains: 'padding' },
    config: baseConfig,
  };
}

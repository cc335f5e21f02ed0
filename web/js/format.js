// Numbers and MPR values as text for the views, and MPR equality. Pure: no DOM.

// MPR values arrive as binary floats (0.30000000000000004); show them as typed.
export function formatMpr(m) {
  if (m === null || m === undefined || Number.isNaN(Number(m))) return '';
  return String(Number(Number(m).toFixed(6)));
}

export function formatNumber(x, digits = 4) {
  if (x === null || x === undefined) return '—';
  if (typeof x !== 'number') return String(x);
  if (!Number.isFinite(x)) return String(x);
  if (Number.isInteger(x)) return String(x);
  const a = Math.abs(x);
  if (a !== 0 && (a < 1e-3 || a >= 1e6)) return Number(x.toPrecision(digits)).toExponential();
  return String(Number(x.toPrecision(digits)));
}

export function sameMpr(a, b) {
  return Math.abs(Number(a) - Number(b)) < 1e-9;
}

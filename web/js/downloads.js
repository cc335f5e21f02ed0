// What the download buttons write: the summary as CSV, and file names safe on every OS.

import { summaryTable } from './tables.js';

function csvCell(v) {
  if (v === null || v === undefined) return '';
  const s = typeof v === 'number' ? String(v) : String(v);
  return /[",\n\r]/.test(s) ? `"${s.replace(/"/g, '""')}"` : s;
}

export function toCsv(header, rows) {
  return [header, ...rows].map((r) => r.map(csvCell).join(',')).join('\r\n') + '\r\n';
}

export function summaryCsv(summary) {
  const t = summaryTable(summary);
  return toCsv(t.header, t.rows);
}

// A file name safe on every OS: "study-3-crash-rate.svg".
export function slug(s) {
  return String(s).toLowerCase().replace(/[^a-z0-9.]+/g, '-').replace(/^-+|-+$/g, '').slice(0, 80) || 'chart';
}

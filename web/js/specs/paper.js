// The paper's figures of one study as a list of Vega-Lite specs: the Paper view
// (views/paper.js) draws them next to the claims table, and `platoonlab reproduce`'s
// report.html draws the same list. Pure: a function of the summary document only.
// (a) crashes by car per MPR for each algorithm (Figs. 2–5), (b) crash rate vs MPR
// with its 95 % CI (Fig. 6), (c) energy loss vs MPR (Fig. 7), (d) energy loss per
// crash at MPR 0.2/0.5/0.8 (Figs. 8–10), (e) crash location by algorithm at MPR
// 0.2/0.5/0.8 (Figs. 11–13).

import { formatMpr, sameMpr } from '../format.js';
import { algorithmsOf, mprsOf, defaultMprChoices } from '../summary.js';
import { crashByCarSpec, crashRateSpec, energySpec, histogramSpec, crashLocationSpec } from './study.js';

// The MPRs at which the paper draws its histograms and crash locations.
export const PAPER_MPRS = [0.2, 0.5, 0.8];

// The study's MPRs among the paper's 0.2/0.5/0.8; when it has none of them, the
// ones nearest (so a study on 0, 0.5, 1 shows 0.5, one on 0.3 shows 0.3).
export function paperMprs(summary) {
  const mprs = mprsOf(summary);
  const exact = mprs.filter((m) => PAPER_MPRS.some((t) => sameMpr(m, t)));
  return exact.length ? exact : defaultMprChoices(mprs, PAPER_MPRS);
}

// [{name, group, spec, emptyText?}] in the paper's order; `name` is unique and
// stable (the figure's data-chart), `group` one of 'by-car', 'trends',
// 'histograms', 'location'.
export function paperFigures(summary) {
  const figures = [];
  if (!summary || !(summary.points || []).length) return figures;
  for (const alg of algorithmsOf(summary)) {
    figures.push({ name: `paper-by-car-${alg}`, group: 'by-car', spec: crashByCarSpec(summary, alg) });
  }
  figures.push({ name: 'paper-crash-rate', group: 'trends', spec: crashRateSpec(summary) });
  figures.push({ name: 'paper-energy', group: 'trends', spec: energySpec(summary) });
  const mprs = paperMprs(summary);
  for (const m of mprs) {
    figures.push({ name: `paper-histogram-${formatMpr(m)}`, group: 'histograms', spec: histogramSpec(summary, m),
      emptyText: `No crashes at MPR ${formatMpr(m)}.` });
  }
  for (const m of mprs) {
    figures.push({ name: `paper-location-${formatMpr(m)}`, group: 'location', spec: crashLocationSpec(summary, m) });
  }
  return figures;
}

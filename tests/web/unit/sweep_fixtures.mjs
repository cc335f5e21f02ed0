// Sweep summaries shaped like the server's (docs/api.md, "Sweeps and comparisons"):
// summary() points with a "sweep" object per point, values the tests can see.
import { point, ssmOf } from './fixtures.mjs';

// Every algorithm x sweep point x MPR; `axes` is [{key, values}] (one or two).
// The crash rate rises with the sweep index so the tests can tell the cells apart.
export function sweepSummary(algorithms, mprs, axes, { schema = 1 } = {}) {
  const points = [];
  const combos = axes.reduce((acc, a) => acc.flatMap((c) => a.values.map((v) => ({ ...c, [a.key]: v }))), [{}]);
  algorithms.forEach((alg, ai) => {
    combos.forEach((sweep, si) => {
      for (const m of mprs) {
        const p = point(alg, m);
        p.sweep = sweep;
        p.crash_rate = 0.01 * (1 + si) + 0.001 * ai + m / 100;
        p.crash_rate_ci95 = [p.crash_rate - 0.002 * (1 + si), p.crash_rate + 0.002 * (1 + si)];
        p.mean_energy_loss_per_iteration_kj = 2 + si + ai;
        if (schema === 2) p.ssm = ssmOf(1 + si / 10);
        points.push(p);
      }
    });
  });
  return { schema: `platoonlab.summary/${schema}`, seed: 7, config: {}, points };
}

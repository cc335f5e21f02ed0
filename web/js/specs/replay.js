// Vega-Lite specs of the replay view (views/replay.js), from one /trajectory
// document: the space–time diagram (crashes marked) and the speed profiles.

import { formatMpr } from '../format.js';
import { base, TYPE_COLORS } from './base.js';

export function trajectoryRows(traj) {
  const types = new Map((traj.cars || []).map((c) => [c.car, c.type]));
  return (traj.samples || []).map((s) => ({
    t: s.t, car: s.car, type: s.type || types.get(s.car) || 'HV', x: s.x, v: s.v, a: s.a,
    carLabel: `car ${s.car} (${s.type || types.get(s.car) || 'HV'})`,
  }));
}

export function crashMarks(traj) {
  // Place each crash on the striking car's own trace at the crash time.
  const bySample = new Map();
  for (const s of traj.samples || []) bySample.set(`${s.car}@${Math.round(s.t * 1000)}`, s);
  const dt = traj.dt_s || 0.1;
  return (traj.crashes || []).map((c) => {
    const t = c.time_s ?? c.t;
    const k = Math.round(t / dt) * dt;
    const s = bySample.get(`${c.car}@${Math.round(k * 1000)}`) || bySample.get(`${c.car}@${Math.round(t * 1000)}`);
    return { car: c.car, t, x: s ? s.x : null, v: s ? s.v : null,
      impact_speed: c.impact_speed_mps ?? c.impact_speed ?? null,
      energy: c.energy_loss_j ?? c.energy_loss ?? null };
  }).filter((m) => m.x !== null);
}

const typeScale = { domain: ['leader', 'HV', 'ICV'], range: [TYPE_COLORS.leader, TYPE_COLORS.HV, TYPE_COLORS.ICV] };
const dashScale = { domain: ['leader', 'HV', 'ICV'], range: [[1, 0], [6, 3], [1, 0]] };

function replayTitle(traj) {
  return `${traj.algorithm} · MPR ${formatMpr(traj.mpr)} · iteration ${traj.iteration}`;
}

export function spaceTimeSpec(traj) {
  const rows = trajectoryRows(traj);
  const crashes = crashMarks(traj);
  return {
    ...base(`Space–time diagram: ${replayTitle(traj)}`,
      'Position of every car over time, one line per car; HV dashed, ICV solid; crashes marked with crosses'),
    height: 320,
    layer: [
      {
        data: { values: rows },
        mark: { type: 'line', strokeWidth: 1.5 },
        encoding: {
          x: { field: 't', type: 'quantitative', title: 'time (s)', axis: { tickCount: 10 } },
          y: { field: 'x', type: 'quantitative', title: 'position (m)', scale: { zero: false } },
          detail: { field: 'car', type: 'nominal' },
          color: { field: 'type', type: 'nominal', title: 'car type', scale: typeScale },
          strokeDash: { field: 'type', type: 'nominal', title: 'car type', scale: dashScale },
          tooltip: [{ field: 'carLabel', title: 'car' }, { field: 't', title: 't (s)' }, { field: 'x', title: 'x (m)', format: '.2f' }],
        },
      },
      {
        data: { values: crashes },
        mark: { type: 'point', shape: 'cross', size: 200, filled: true, color: '#000000', stroke: '#ffffff', strokeWidth: 0.5 },
        encoding: {
          x: { field: 't', type: 'quantitative' },
          y: { field: 'x', type: 'quantitative' },
          tooltip: [{ field: 'car', title: 'crash at car' }, { field: 't', title: 't (s)', format: '.1f' },
            { field: 'impact_speed', title: 'impact speed (m/s)', format: '.2f' }],
        },
      },
    ],
  };
}

export function speedSpec(traj) {
  const rows = trajectoryRows(traj);
  return {
    ...base(`Speed profiles: ${replayTitle(traj)}`, 'Speed of every car over time, one line per car; HV dashed, ICV solid'),
    data: { values: rows },
    mark: { type: 'line', strokeWidth: 1.2 },
    encoding: {
      x: { field: 't', type: 'quantitative', title: 'time (s)', axis: { tickCount: 10 } },
      y: { field: 'v', type: 'quantitative', title: 'speed (m/s)' },
      detail: { field: 'car', type: 'nominal' },
      color: { field: 'type', type: 'nominal', title: 'car type', scale: typeScale },
      strokeDash: { field: 'type', type: 'nominal', title: 'car type', scale: dashScale },
      tooltip: [{ field: 'carLabel', title: 'car' }, { field: 't', title: 't (s)' }, { field: 'v', title: 'v (m/s)', format: '.2f' }],
    },
  };
}

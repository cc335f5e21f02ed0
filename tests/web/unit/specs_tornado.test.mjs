// web/js/specs/tornado.js against a real platoonlab.sensitivity/1 document
// (sensitivity.fixture.json: `platoonlab sensitivity --algorithm SD --mpr 0.5
// --iterations 200 --set icv.comm_delay_steps=0`, so that key is one-sided):
// one bar and one CI rule per moved side, the largest change on top, the
// one-sided parameter marked, for the crash rate and the energy.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import { TORNADO_MEASURES, tornadoRows, tornadoOrder, tornadoSpec, parameterLabel } from '../../../web/js/specs/tornado.js';
import { renderMarks } from './render.mjs';

const doc = JSON.parse(fs.readFileSync(new URL('./sensitivity.fixture.json', import.meta.url), 'utf8'));

test('the fixture is a sensitivity document with a one-sided parameter', () => {
  assert.equal(doc.schema, 'platoonlab.sensitivity/1');
  assert.ok(doc.parameters.length >= 2);
  assert.ok(doc.parameters.some((p) => p.one_sided));
});

for (const m of TORNADO_MEASURES) {
  test(`tornado of ${m.key}: a bar and an interval per moved side, the numbers of the document`, async () => {
    const rows = tornadoRows(doc, m.key);
    const sides = doc.parameters.reduce((n, p) => n + (p.down ? 1 : 0) + (p.up ? 1 : 0), 0);
    assert.equal(rows.length, sides);
    for (const p of doc.parameters) {
      for (const d of ['down', 'up']) {
        const r = rows.find((x) => x.key === p.key && x.direction === d);
        if (!p[d]) { assert.equal(r, undefined, `${p.key} ${d}`); continue; }
        assert.equal(r.difference, p[d][m.key].difference);
        assert.equal(r.lo, p[d][m.key].ci95[0]);
        assert.equal(r.hi, p[d][m.key].ci95[1]);
        assert.equal(r.moved, p[d].value);
      }
    }
    // largest |change| first
    const order = tornadoOrder(rows);
    const reach = (label) => Math.max(...rows.filter((r) => r.label === label).map((r) => Math.abs(r.difference)));
    for (let i = 1; i < order.length; i++) assert.ok(reach(order[i - 1]) >= reach(order[i]), order.join(', '));
    const one = doc.parameters.find((p) => p.one_sided);
    assert.ok(order.includes(parameterLabel(one)));
    assert.match(parameterLabel(one), /one-sided/);
    const spec = tornadoSpec(doc, m.key);
    assert.deepEqual(spec.layer[0].encoding.y.sort, order);
    const { counts, svg } = await renderMarks(spec);
    assert.equal(counts.rect, sides);
    assert.equal(counts.rule, sides + 1); // the intervals and the zero line
    assert.ok(svg.includes('one-sided'));
  });
}

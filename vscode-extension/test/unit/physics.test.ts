/**
 * results/physics.ts: the optional `physics` object of a validated grasp, as the
 * results panel reads and shows it.
 */
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { describe, it } from 'node:test';

import { graspRows, parsePlanResult, ResultError } from '../../src/results/resultModel';

const root = resolve(__dirname, '..', '..');
const text = readFileSync(join(root, 'test', 'fixtures', 'results', 'spray-plan.json'), 'utf8');

const physics = {
  engine: 'mujoco 3.3.0',
  held: false,
  tests: [
    { name: 'gravity +x', held: true, displacement: 0.001, rotation: 0.01 },
    { name: 'gravity -z', held: false, displacement: 'Infinity', rotation: 1.2 },
  ],
  joint_push: { joint: 'trigger_joint', moved: 0.3, direction_ok: true },
};

function withPhysics(p: unknown): any {
  const data = JSON.parse(text);
  data.grasps[0].physics = p;
  return data;
}

describe('physics of a validated grasp', () => {
  it('is read when present and shown in the grasp row', () => {
    const plan = parsePlanResult(withPhysics(physics));
    const p = plan.grasps[0].physics!;
    assert.equal(p.held, false);
    assert.equal(p.tests[1].displacement, Infinity);
    assert.deepEqual(p.joint_push, { joint: 'trigger_joint', moved: 0.3, direction_ok: true });
    const rows = graspRows(plan);
    assert.equal(rows[0].physics, 'slips: gravity -z, trigger_joint pushed');
    assert.equal(rows[1].physics, '—');
  });

  it('says held, and a replay that could not run says why', () => {
    const held = { ...physics, held: true, tests: [physics.tests[0]], joint_push: null };
    assert.equal(graspRows(parsePlanResult(withPhysics(held)))[0].physics, 'held');
    const error = { engine: 'mujoco 3.3.0', held: false, tests: [], joint_push: null, reason: 'no URDF' };
    assert.equal(graspRows(parsePlanResult(withPhysics(error)))[0].physics, 'error: no URDF');
  });

  it('a malformed physics object is a ResultError with its place', () => {
    const bad = { ...physics, tests: [{ name: 'gravity +x', held: 'yes', displacement: 0, rotation: 0 }] };
    assert.throws(
      () => parsePlanResult(withPhysics(bad)),
      (err: unknown) => err instanceof ResultError && err.where === 'grasps[0].physics.tests[0].held',
    );
  });
});

/**
 * results/resultModel.ts: reading a gddl-plan/1 result (with the server's `scene`)
 * and the rows of the panel's tables.
 */
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { describe, it } from 'node:test';

import {
  criteriaRows,
  formatNumber,
  graspRows,
  parsePlanResult,
  parsePlanResultText,
  planSummary,
  ResultError,
} from '../../src/results/resultModel';

const root = resolve(__dirname, '..', '..');
const FIXTURE = join(root, 'test', 'fixtures', 'results', 'spray-plan.json');
const text = readFileSync(FIXTURE, 'utf8');
const fresh = (): any => JSON.parse(text);

function throwsAt(data: unknown, where: string | RegExp, message?: RegExp): void {
  assert.throws(
    () => parsePlanResult(data),
    (err: unknown) => {
      assert.ok(err instanceof ResultError, `a ResultError, got ${String(err)}`);
      if (typeof where === 'string') assert.equal(err.where, where, err.message);
      else assert.match(err.message, where);
      if (message) assert.match(err.message, message);
      return true;
    },
  );
}

describe('parsing a result', () => {
  it('reads the fixture into typed data', () => {
    const plan = parsePlanResultText(text);
    assert.equal(plan.schema, 'gddl-plan/1');
    assert.equal(plan.specification, 'sdh_spray_with_spray_bottle');
    assert.equal(plan.hand, 'sdh');
    assert.equal(plan.object, 'spray_bottle');
    assert.deepEqual([plan.samples, plan.seed, plan.candidates], [64, 7, 41]);
    assert.equal(plan.timings.total, 2.5);
    assert.equal(plan.grasps.length, 2);
    const [g1, g2] = plan.grasps;
    assert.equal(g1.rank, 1);
    assert.equal(g1.passed, true);
    assert.equal(g1.wrist_pose.matrix[0][3], -0.1365);
    assert.equal(g1.contacts.length, 3);
    assert.deepEqual(g1.contacts[1].regions, ['BottleBodyRegion']);
    assert.equal(g1.criteria.length, 5);
    assert.equal(g2.score, -Infinity, '"-Infinity" becomes a number');
    assert.equal(g2.criteria[1].value, null);
    assert.equal(g2.criteria[0].threshold, null);
    assert.ok(plan.scene);
    assert.equal(plan.scene.object[0].kind, 'cylinder');
    assert.deepEqual(plan.scene.object[0].size, [0.045, 0.2]);
    assert.equal(plan.scene.regions[0].usage, 'Forbidden');
    assert.equal(plan.scene.hands.length, 2);
    assert.equal(plan.scene.hands[1][0].link, 'sdh_palm_link');
  });

  it('accepts a result without a scene, and "Infinity"/"NaN" numbers', () => {
    const data = fresh();
    delete data.scene;
    data.grasps[0].criteria[0].value = 'Infinity';
    data.grasps[0].criteria[1].value = 'NaN';
    const plan = parsePlanResult(data);
    assert.equal(plan.scene, undefined);
    assert.equal(plan.grasps[0].criteria[0].value, Infinity);
    assert.ok(Number.isNaN(plan.grasps[0].criteria[1].value));
  });

  it('refuses another schema, or none', () => {
    const data = fresh();
    data.schema = 'gddl-plan/2';
    throwsAt(data, /not a gddl-plan\/1 result \(schema "gddl-plan\/2"\)/);
    delete data.schema;
    throwsAt(data, /not a gddl-plan\/1 result \(no "schema" field\)/);
    throwsAt([1, 2], /not a gddl-plan\/1 result: the document is an array/);
    throwsAt(null, /the document is null/);
  });

  it('says when the text is not JSON', () => {
    assert.throws(() => parsePlanResultText('{"schema": "gddl-plan/1", '), (err: unknown) => {
      assert.ok(err instanceof ResultError);
      assert.match(err.message, /^not valid JSON \(/);
      return true;
    });
  });

  it('names the place and the problem of malformed data', () => {
    let data = fresh();
    data.grasps[1].contacts[0].point = [1, 2];
    throwsAt(data, 'grasps[1].contacts[0].point', /expected 3 numbers, got an array/);

    data = fresh();
    delete data.grasps[0].passed;
    throwsAt(data, 'grasps[0].passed', /expected true or false, got undefined/);

    data = fresh();
    data.grasps[0].criteria[2].value = 'a lot';
    throwsAt(data, 'grasps[0].criteria[2].value', /expected a number, got the string "a lot"/);

    data = fresh();
    data.grasps[0].wrist_pose.matrix.pop();
    throwsAt(data, 'grasps[0].wrist_pose.matrix', /4 rows/);

    data = fresh();
    data.samples = 1.5;
    throwsAt(data, 'samples', /an integer/);

    data = fresh();
    data.grasps = {};
    throwsAt(data, 'grasps', /expected an array, got an object/);
  });

  it('checks the scene: kinds, sizes, mesh faces, usages and one hand list per grasp', () => {
    let data = fresh();
    data.scene.object[0].kind = 'torus';
    throwsAt(data, 'scene.object[0].kind', /one of box, cylinder, sphere, cone, mesh/);

    data = fresh();
    data.scene.regions[0].size = [0.2];
    throwsAt(data, 'scene.regions[0].size', /2 numbers for a cone/);

    data = fresh();
    data.scene.hands[0][1].size = [0.02, -0.02, 0.06];
    throwsAt(data, 'scene.hands[0][1].size', /positive/);

    data = fresh();
    data.scene.regions[1].usage = 'Optional';
    throwsAt(data, 'scene.regions[1].usage', /Forbidden, Required, Hint or null/);

    data = fresh();
    data.scene.hands.pop();
    throwsAt(data, 'scene.hands', /1 hand lists for 2 grasps/);

    data = fresh();
    data.scene.object.push({
      link: 'cap', kind: 'mesh', size: [], pose: data.scene.object[0].pose,
      vertices: [[0, 0, 0], [1, 0, 0], [0, 1, 0]], faces: [[0, 1, 3]],
    });
    throwsAt(data, 'scene.object[1].faces[0]', /vertex indices from 0 to 2/);

    data = fresh();
    data.scene.object[0].pose[2][3] = 'Infinity';
    throwsAt(data, 'scene.object[0].pose[2][3]', /a finite number/);
  });

  it('reads a mesh part and a region without usage', () => {
    const data = fresh();
    data.scene.object.push({
      link: 'cap', kind: 'mesh', size: [], pose: data.scene.object[0].pose,
      vertices: [[0, 0, 0], [1, 0, 0], [0, 1, 0]], faces: [[0, 1, 2]],
    });
    data.scene.regions[1].usage = null;
    const plan = parsePlanResult(data);
    assert.deepEqual(plan.scene!.object[1].faces, [[0, 1, 2]]);
    assert.equal(plan.scene!.regions[1].usage, null);
  });
});

describe('table rows', () => {
  const plan = parsePlanResultText(text);

  it('one row per grasp: rank, passed, score, epsilon, task scale, failing criteria', () => {
    const rows = graspRows(plan);
    assert.equal(rows.length, 2);
    assert.deepEqual(
      rows.map(({ index, rank, passed, score, epsilon, taskScale, failing, contacts }) => ({
        index, rank, passed, score, epsilon, taskScale, failing, contacts,
      })),
      [
        { index: 0, rank: 1, passed: true, score: 2.5, epsilon: 0.0812, taskScale: 1.31, failing: [], contacts: 3 },
        {
          index: 1, rank: 2, passed: false, score: -Infinity, epsilon: 0, taskScale: 0,
          failing: [
            'ForceClosure (spray_task.carry)',
            'EpsilonQuality (spray_task.carry)',
            'TaskWrenchSpace (spray_task.carry)',
            'RegionUsage (spray_task.spray)',
          ],
          contacts: 2,
        },
      ],
    );
    assert.equal(rows[0].choice, 'rear_approach_strategy: small_cylindrical_power_grasp + hook_finger_2');
  });

  it('epsilon comes from ForceClosure when there is no EpsilonQuality (as gddl plan writes it)', () => {
    const data = JSON.parse(text);
    for (const g of data.grasps) g.criteria = g.criteria.filter((c: any) => c.criterion !== 'EpsilonQuality');
    data.grasps[0].criteria.find((c: any) => c.criterion === 'ForceClosure').value = 0.0909;
    assert.deepEqual(graspRows(parsePlanResult(data)).map((r) => r.epsilon), [0.0909, 0]);
    for (const g of data.grasps) g.criteria = g.criteria.filter((c: any) => c.criterion !== 'ForceClosure');
    assert.deepEqual(graspRows(parsePlanResult(data)).map((r) => r.epsilon), [null, null]);
  });

  it('per-criterion rows of the selected grasp', () => {
    const rows = criteriaRows(plan, 1);
    assert.equal(rows.length, 4);
    assert.deepEqual(rows[3], {
      task: 'spray_task.spray',
      criterion: 'RegionUsage',
      value: 0,
      threshold: null,
      verdict: 'fail',
      reason: 'sdh_finger_21_link intersects the Forbidden region BottleSprayConeRegion',
    });
    assert.deepEqual(criteriaRows(plan, 0)[1], {
      task: 'spray_task.carry', criterion: 'EpsilonQuality', value: 0.0812, threshold: 0.05, verdict: 'pass', reason: null,
    });
    assert.deepEqual(criteriaRows(plan, 2), []);
    assert.deepEqual(criteriaRows(plan, -1), []);
  });

  it('a summary with the criteria that failed most', () => {
    const s = planSummary(plan);
    assert.equal(s.passed, 1);
    assert.equal(s.grasps, 2);
    assert.equal(s.seconds, 2.5);
    assert.deepEqual(s.mostFailed.map((f) => f.criterion), ['EpsilonQuality', 'ForceClosure', 'RegionUsage', 'TaskWrenchSpace']);
  });

  it('formats numbers for the table', () => {
    assert.equal(formatNumber(null), '—');
    assert.equal(formatNumber(Infinity), '∞');
    assert.equal(formatNumber(-Infinity), '−∞');
    assert.equal(formatNumber(NaN), 'NaN');
    assert.equal(formatNumber(0), '0');
    assert.equal(formatNumber(0.081234), '0.08123');
    assert.equal(formatNumber(2.5), '2.5');
    assert.equal(formatNumber(1234.5678), '1235');
    assert.equal(formatNumber(0.0000123), '1.23e-5');
  });
});

/**
 * The optional `physics` object of a validated grasp (docs/planner.md, "Physics
 * validation"): parsing and the panel's one-line verdict. Pure: no `vscode` import.
 */

export interface PhysicsTest {
  name: string;
  held: boolean;
  /** Largest displacement of the object's centre of mass during the test, m. */
  displacement: number;
  /** Largest rotation of the object during the test, rad. */
  rotation: number;
}

export interface JointPush {
  joint: string;
  /** How far the closed hand moved the joint (rad or m, signed). */
  moved: number;
  direction_ok: boolean;
}

export interface PhysicsResult {
  engine: string;
  held: boolean;
  tests: PhysicsTest[];
  joint_push: JointPush | null;
  /** Why the grasp could not be replayed (then `held` is false). */
  reason?: string;
}

type Fail = (where: string, expected: string, got: unknown) => never;
const NON_FINITE: Record<string, number> = { Infinity: Infinity, '-Infinity': -Infinity, NaN: NaN };

/** Validates a `physics` object; `fail` throws the result model's ResultError. */
export function parsePhysics(v: unknown, where: string, fail: Fail): PhysicsResult {
  const o = record(v, where, fail);
  const text = (x: unknown, w: string): string => (typeof x === 'string' ? x : fail(w, 'a string', x));
  const flag = (x: unknown, w: string): boolean => (typeof x === 'boolean' ? x : fail(w, 'true or false', x));
  const num = (x: unknown, w: string): number =>
    typeof x === 'number' ? x : typeof x === 'string' && x in NON_FINITE ? NON_FINITE[x] : fail(w, 'a number', x);
  const tests = o.tests ?? [];
  if (!Array.isArray(tests)) fail(`${where}.tests`, 'an array', tests);
  const out: PhysicsResult = {
    engine: text(o.engine, `${where}.engine`),
    held: flag(o.held, `${where}.held`),
    tests: (tests as unknown[]).map((t, i) => {
      const w = `${where}.tests[${i}]`;
      const r = record(t, w, fail);
      return {
        name: text(r.name, `${w}.name`),
        held: flag(r.held, `${w}.held`),
        displacement: num(r.displacement, `${w}.displacement`),
        rotation: num(r.rotation, `${w}.rotation`),
      };
    }),
    joint_push: null,
  };
  if (o.joint_push !== null && o.joint_push !== undefined) {
    const w = `${where}.joint_push`;
    const p = record(o.joint_push, w, fail);
    out.joint_push = {
      joint: text(p.joint, `${w}.joint`),
      moved: num(p.moved, `${w}.moved`),
      direction_ok: flag(p.direction_ok, `${w}.direction_ok`),
    };
  }
  if (o.reason !== undefined && o.reason !== null) out.reason = text(o.reason, `${where}.reason`);
  return out;
}

function record(v: unknown, where: string, fail: Fail): Record<string, unknown> {
  if (v === null || typeof v !== 'object' || Array.isArray(v)) fail(where, 'an object', v);
  return v as Record<string, unknown>;
}

/**
 * The panel's physics cell: `—` (not replayed), `held`, `slips: gravity +x, …`, or
 * `error: reason`; with `, trigger_joint pushed` / `, trigger_joint not pushed`.
 */
export function physicsLabel(p: PhysicsResult | undefined): string {
  if (!p) return '—';
  if (p.reason) return `error: ${p.reason}`;
  const failed = p.tests.filter((t) => !t.held).map((t) => t.name);
  let label = p.held ? 'held' : `slips: ${failed.join(', ') || 'no test held'}`;
  if (p.joint_push) label += `, ${p.joint_push.joint} ${p.joint_push.direction_ok ? 'pushed' : 'not pushed'}`;
  return label;
}

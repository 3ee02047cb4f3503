import assert from 'node:assert/strict';
import { describe, it } from 'node:test';

import { RestartPolicy } from '../../src/restartPolicy';
import { presentStatus, ServerState } from '../../src/serverStatus';

describe('presentStatus', () => {
  const states: ServerState[] = ['starting', 'running', 'stopped', 'failed'];

  it('gives every state its own text and names it in the tooltip', () => {
    const texts = new Set(states.map((s) => presentStatus(s).text));
    assert.equal(texts.size, states.length);
    for (const s of states) {
      assert.match(presentStatus(s).text, /GDDL/);
      assert.match(presentStatus(s).tooltip, new RegExp(s));
      assert.match(presentStatus(s).tooltip, /output/);
    }
  });

  it('marks failure with the error background and includes the detail', () => {
    const p = presentStatus('failed', 'gddl-lsp not found');
    assert.equal(p.background, 'statusBarItem.errorBackground');
    assert.match(p.tooltip, /gddl-lsp not found/);
    assert.equal(presentStatus('running').background, undefined);
  });
});

describe('RestartPolicy', () => {
  it('allows maxRestarts crashes within the window, then refuses', () => {
    let t = 0;
    const policy = new RestartPolicy({ maxRestarts: 2, windowMs: 1000 }, () => t);
    assert.equal(policy.shouldRestart(), true);
    t = 100;
    assert.equal(policy.shouldRestart(), true);
    t = 200;
    assert.equal(policy.shouldRestart(), false);
  });

  it('forgets crashes older than the window, and on reset', () => {
    let t = 0;
    const policy = new RestartPolicy({ maxRestarts: 1, windowMs: 1000 }, () => t);
    assert.equal(policy.shouldRestart(), true);
    t = 1500;
    assert.equal(policy.shouldRestart(), true);
    t = 1600;
    assert.equal(policy.shouldRestart(), false);
    policy.reset();
    assert.equal(policy.shouldRestart(), true);
  });
});

/**
 * When the server process dies: restart it, unless it has died too often lately.
 * Pure: no `vscode` import; the clock is injected.
 */

export interface RestartPolicyOptions {
  /** Restarts allowed within `windowMs`. */
  maxRestarts: number;
  windowMs: number;
}

export class RestartPolicy {
  private readonly crashes: number[] = [];

  constructor(
    private readonly options: RestartPolicyOptions = { maxRestarts: 4, windowMs: 3 * 60 * 1000 },
    private readonly now: () => number = Date.now,
  ) {}

  /** Records a crash; true if the server should be restarted. */
  shouldRestart(): boolean {
    const t = this.now();
    this.crashes.push(t);
    while (this.crashes.length && this.crashes[0] <= t - this.options.windowMs) this.crashes.shift();
    return this.crashes.length <= this.options.maxRestarts;
  }

  reset(): void {
    this.crashes.length = 0;
  }
}

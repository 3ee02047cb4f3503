/**
 * What the status bar shows for each state of the language server.
 * Pure: no `vscode` import.
 */

export type ServerState = 'starting' | 'running' | 'stopped' | 'failed';

export interface StatusPresentation {
  /** Status bar text, with a codicon. */
  text: string;
  tooltip: string;
  /** Theme colour id for the item's background, if it should stand out. */
  background?: 'statusBarItem.errorBackground' | 'statusBarItem.warningBackground';
}

export function presentStatus(state: ServerState, detail?: string): StatusPresentation {
  const suffix = detail ? `\n${detail}` : '';
  const click = '\nClick to show the server output.';
  switch (state) {
    case 'starting':
      return { text: '$(sync~spin) GDDL', tooltip: `GDDL language server: starting${suffix}${click}` };
    case 'running':
      return { text: '$(check) GDDL', tooltip: `GDDL language server: running${suffix}${click}` };
    case 'stopped':
      return {
        text: '$(circle-slash) GDDL',
        tooltip: `GDDL language server: stopped${suffix}${click}`,
        background: 'statusBarItem.warningBackground',
      };
    case 'failed':
      return {
        text: '$(error) GDDL',
        tooltip: `GDDL language server: failed${suffix}${click}`,
        background: 'statusBarItem.errorBackground',
      };
  }
}

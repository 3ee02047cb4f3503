/**
 * A stand-in for the `vscode` module, just enough for the activation test to run
 * src/extension.ts and vscode-languageclient under plain Node. The test bundle maps
 * `vscode` to this file (esbuild alias). Everything not modelled explicitly is a
 * "universal" no-op that can be called, constructed, subclassed and disposed.
 *
 * `recorder` lets the test set settings and see what the extension did.
 */
import * as path from 'node:path';

type Listener<T> = (e: T) => unknown;

export function universal(): any {
  const target = function () {} as any;
  return new Proxy(target, {
    get(t, key) {
      if (key === 'then') return undefined;
      if (key === Symbol.iterator) return function* () {};
      if (key === Symbol.toPrimitive) return () => '';
      if (key === 'prototype') return t.prototype;
      if (key in t) return t[key];
      return (t[key] = universal());
    },
    apply: () => universal(),
    construct: () => universal(),
  });
}

export const recorder = {
  settings: {} as Record<string, unknown>,
  errors: [] as Array<{ message: string; items: string[] }>,
  infos: [] as string[],
  warnings: [] as Array<{ message: string; items: string[] }>,
  panels: [] as WebviewPanelStub[],
  serializers: new Map<string, unknown>(),
  openedDocuments: [] as unknown[],
  quickPicks: [] as unknown[][],
  /** Which quick pick item the "user" chooses (default: the first). */
  choosePick: (items: unknown[]): unknown => items[0],
  commands: new Map<string, (...args: unknown[]) => unknown>(),
  executed: [] as unknown[][],
  output: [] as string[],
  statusItems: [] as StatusBarItemStub[],
  /** The button the "user" clicks in the next error messages (undefined: none). */
  respond: undefined as string | undefined,
  reset(): void {
    this.respond = undefined;
    this.settings = {};
    this.errors = [];
    this.infos = [];
    this.warnings = [];
    this.panels = [];
    this.serializers.clear();
    this.openedDocuments = [];
    this.quickPicks = [];
    this.choosePick = (items) => items[0];
    this.commands.clear();
    this.executed = [];
    this.output = [];
    this.statusItems = [];
  },
};

export class Disposable {
  constructor(private readonly fn: () => void = () => undefined) {}
  static from(...items: Array<{ dispose(): unknown }>): Disposable {
    return new Disposable(() => items.forEach((i) => i.dispose()));
  }
  dispose(): void {
    this.fn();
  }
}

export class EventEmitter<T> {
  private listeners: Array<Listener<T>> = [];
  event = (listener: Listener<T>): Disposable => {
    this.listeners.push(listener);
    return new Disposable(() => (this.listeners = this.listeners.filter((l) => l !== listener)));
  };
  fire(e: T): void {
    [...this.listeners].forEach((l) => l(e));
  }
  dispose(): void {
    this.listeners = [];
  }
}

export class CancellationError extends Error {}

export class CancellationTokenSource {
  private readonly emitter = new EventEmitter<void>();
  token = { isCancellationRequested: false, onCancellationRequested: this.emitter.event };
  cancel(): void {
    this.token.isCancellationRequested = true;
    this.emitter.fire();
  }
  dispose(): void {}
}

export class Uri {
  private constructor(readonly scheme: string, readonly fsPath: string) {}
  static file(p: string): Uri {
    return new Uri('file', p);
  }
  static parse(s: string): Uri {
    return s.startsWith('file://') ? new Uri('file', decodeURIComponent(s.slice(7))) : new Uri(s.split(':')[0], s);
  }
  static joinPath(base: Uri, ...parts: string[]): Uri {
    return new Uri(base.scheme, path.join(base.fsPath, ...parts));
  }
  get path(): string {
    return this.fsPath;
  }
  toString(): string {
    return `${this.scheme}://${this.fsPath}`;
  }
  with(): Uri {
    return this;
  }
  toJSON(): unknown {
    return { scheme: this.scheme, path: this.fsPath };
  }
}

export class ThemeColor {
  constructor(readonly id: string) {}
}

export enum StatusBarAlignment {
  Left = 1,
  Right = 2,
}

export enum ProgressLocation {
  SourceControl = 1,
  Window = 10,
  Notification = 15,
}

class StatusBarItemStub {
  text = '';
  tooltip: unknown = '';
  command: unknown;
  name: string | undefined;
  backgroundColor: ThemeColor | undefined;
  visible = false;
  history: string[] = [];
  constructor(readonly id: string) {}
  show(): void {
    this.visible = true;
  }
  hide(): void {
    this.visible = false;
  }
  dispose(): void {}
}

export enum ViewColumn {
  Active = -1,
  Beside = -2,
  One = 1,
  Two = 2,
}

/** A webview panel that records what the extension posts and lets a test answer. */
export class WebviewWebStub {
  html = '';
  options: unknown;
  readonly cspSource = 'vscode-webview://stub';
  readonly posted: unknown[] = [];
  private readonly receive = new EventEmitter<unknown>();
  readonly onDidReceiveMessage = this.receive.event;
  async postMessage(message: unknown): Promise<boolean> {
    this.posted.push(JSON.parse(JSON.stringify(message)));
    return true;
  }
  asWebviewUri(uri: Uri): Uri {
    return Uri.parse(`vscode-webview://stub${uri.fsPath}`);
  }
  /** What the webview script would send. */
  send(message: unknown): void {
    this.receive.fire(message);
  }
}

export class WebviewPanelStub {
  readonly webview = new WebviewWebStub();
  disposed = false;
  reveals = 0;
  viewColumn: ViewColumn | undefined = ViewColumn.Two;
  private readonly disposeEmitter = new EventEmitter<void>();
  readonly onDidDispose = this.disposeEmitter.event;
  readonly onDidChangeViewState = new EventEmitter<unknown>().event;
  constructor(
    readonly viewType: string,
    public title: string,
    readonly showOptions: unknown,
    readonly options: unknown,
  ) {}
  reveal(): void {
    this.reveals++;
  }
  dispose(): void {
    if (this.disposed) return;
    this.disposed = true;
    this.disposeEmitter.fire();
  }
}

function lookup(obj: unknown, key: string | undefined): unknown {
  if (!key) return obj;
  let cur: any = obj;
  for (const part of key.split('.')) {
    if (cur === null || typeof cur !== 'object') return undefined;
    cur = cur[part];
  }
  return cur;
}

/** Settings are given flat (`gddl.plan.samples`); this nests them. */
function nestedSettings(): Record<string, unknown> {
  const root: Record<string, any> = {};
  for (const [key, value] of Object.entries(recorder.settings)) {
    const parts = key.split('.');
    let cur = root;
    for (const p of parts.slice(0, -1)) cur = cur[p] ??= {};
    cur[parts[parts.length - 1]] = value;
  }
  return root;
}

const configEmitter = new EventEmitter<unknown>();
const trustEmitter = new EventEmitter<void>();

export const workspace: any = new Proxy(
  {
    workspaceFolders: [] as unknown[],
    textDocuments: [],
    isTrusted: true,
    getConfiguration(section?: string) {
      const sub = () => lookup(nestedSettings(), section);
      return {
        get: (key: string, dflt?: unknown) => lookup(sub(), key) ?? dflt,
        has: (key: string) => lookup(sub(), key) !== undefined,
        inspect: () => undefined,
        update: async () => undefined,
      };
    },
    onDidChangeConfiguration: configEmitter.event,
    onDidGrantWorkspaceTrust: trustEmitter.event,
  },
  {
    get(t: any, key) {
      if (key in t) return t[key];
      return (t[key] = universal());
    },
  },
);

export const window: any = new Proxy(
  {
    createOutputChannel(name: string) {
      return {
        name,
        append: (s: string) => recorder.output.push(s),
        appendLine: (s: string) => recorder.output.push(s),
        replace: (s: string) => recorder.output.push(s),
        clear: () => undefined,
        show: () => undefined,
        hide: () => undefined,
        dispose: () => undefined,
      };
    },
    createStatusBarItem(id: string) {
      const item = new StatusBarItemStub(id);
      recorder.statusItems.push(item);
      return item;
    },
    async showErrorMessage(message: string, ...items: string[]) {
      recorder.errors.push({ message, items });
      return recorder.respond !== undefined && items.includes(recorder.respond) ? recorder.respond : undefined;
    },
    async showInformationMessage(message: string) {
      recorder.infos.push(message);
      return undefined;
    },
    async showWarningMessage(message: string, ...items: string[]) {
      recorder.warnings.push({ message, items });
      return undefined;
    },
    createWebviewPanel(viewType: string, title: string, showOptions: unknown, options: unknown) {
      const panel = new WebviewPanelStub(viewType, title, showOptions, options);
      recorder.panels.push(panel);
      return panel;
    },
    registerWebviewPanelSerializer(viewType: string, serializer: unknown) {
      recorder.serializers.set(viewType, serializer);
      return new Disposable(() => recorder.serializers.delete(viewType));
    },
    async showQuickPick(items: unknown[]) {
      recorder.quickPicks.push(items);
      return recorder.choosePick(items);
    },
    async showOpenDialog() {
      return undefined;
    },
    async showTextDocument(doc: unknown) {
      recorder.openedDocuments.push(doc);
      return undefined;
    },
    activeTextEditor: undefined,
    visibleTextEditors: [],
  },
  {
    get(t: any, key) {
      if (key in t) return t[key];
      return (t[key] = universal());
    },
  },
);

export const commands = {
  registerCommand(id: string, fn: (...args: unknown[]) => unknown): Disposable {
    recorder.commands.set(id, fn);
    return new Disposable(() => recorder.commands.delete(id));
  },
  async executeCommand(...args: unknown[]): Promise<unknown> {
    recorder.executed.push(args);
    return undefined;
  },
};

export const extensions = { getExtension: () => undefined };
export const env = { appName: 'Visual Studio Code (stub)', language: 'en', openExternal: async () => true };
export const version = '1.82.0';

export const languages: any = universal();

// Anything else the client touches (classes it subclasses, enums it reads).
export const CompletionItem = universal();
export const CodeLens = universal();
export const DocumentLink = universal();
export const InlayHint = universal();
export const SymbolInformation = universal();
export const CallHierarchyItem = universal();
export const TypeHierarchyItem = universal();
export const CodeAction = universal();
export const Diagnostic = universal();
export const TabInputText = universal();
export const TabInputTextDiff = universal();
export const TabInputCustom = universal();
export const Range = universal();
export const Position = universal();
export const Location = universal();
export const RelativePattern = universal();
export const DiagnosticSeverity = universal();
export const SnippetString = universal();
export const MarkdownString = universal();
export const TextEdit = universal();
export const WorkspaceEdit = universal();
export const FileSystemWatcher = universal();

/**
 * The GDDL extension: a thin client that starts `gddl-lsp --stdio` and shows what it
 * sends. No language logic lives here (see DESIGN.md); the decisions that can be
 * tested without VS Code are in serverCommand.ts, settings.ts, serverStatus.ts and
 * restartPolicy.ts, and those of the plan results panel in results/ (resultModel.ts,
 * scene.ts, controller.ts, planCommand.ts).
 */

import { existsSync } from 'node:fs';
import { join } from 'node:path';
import * as vscode from 'vscode';
import {
  CloseAction,
  CloseHandlerResult,
  ErrorAction,
  ErrorHandler,
  ErrorHandlerResult,
  Executable,
  LanguageClient,
  LanguageClientOptions,
  RevealOutputChannelOn,
  State,
} from 'vscode-languageclient/node';

import { activePythonInterpreter } from './pythonExtension';
import { planUi, registerResultsPanelSerializer, showPlanResult } from './results/commands';
import { ResultsPanel } from './results/panel';
import { planGraspMiddleware } from './results/planCommand';
import { RestartPolicy } from './restartPolicy';
import {
  formatCommandLine,
  isExecutableFile,
  resolveServerCommand,
  ServerCommand,
  ServerNotFound,
} from './serverCommand';
import { presentStatus, ServerState } from './serverStatus';
import {
  affectsServerProcess,
  initializationOptions,
  readSettings,
  SECTION,
  shapeConfigurationResult,
} from './settings';

const CLIENT_ID = 'gddl';
const CLIENT_NAME = 'GDDL Language Server';
const OPEN_SETTINGS = 'Open Settings';
const INSTALL_INSTRUCTIONS = 'Show Install Instructions';
const SHOW_OUTPUT = 'Show Output';
const RESTART = 'Restart Server';
const STOP_TIMEOUT_MS = 2000;

let controller: ServerController | undefined;

export async function activate(context: vscode.ExtensionContext): Promise<void> {
  const output = vscode.window.createOutputChannel(CLIENT_NAME);
  const statusItem = vscode.window.createStatusBarItem('gddl.serverStatus', vscode.StatusBarAlignment.Right, 100);
  statusItem.name = CLIENT_NAME;
  statusItem.command = 'gddl.showOutput';

  const ctl = new ServerController(context, output, statusItem);
  controller = ctl;
  context.subscriptions.push(
    output,
    statusItem,
    ctl,
    vscode.commands.registerCommand('gddl.restartServer', () => ctl.restart('restart requested')),
    vscode.commands.registerCommand('gddl.showOutput', () => output.show(true)),
    vscode.commands.registerCommand('gddl.showPlanResult', (arg?: unknown) => showPlanResult(context.extensionUri, arg)),
    // Progress shows in the status bar, which has no Cancel button: this (and the
    // "Planning… (cancel)" code lens) asks the server to stop every running plan.
    vscode.commands.registerCommand('gddl.cancelPlanning', () => cancelPlanning()),
    registerResultsPanelSerializer(context.extensionUri),
    { dispose: () => ResultsPanel.instance?.dispose() },
    vscode.workspace.onDidChangeConfiguration((e) => {
      if (affectsServerProcess((s) => e.affectsConfiguration(s))) void ctl.restart('gddl.server settings changed');
    }),
    vscode.workspace.onDidGrantWorkspaceTrust(() => void ctl.restart('workspace trusted')),
  );
  await ctl.start();
}

export async function deactivate(): Promise<void> {
  await controller?.stop();
  controller = undefined;
}

class ServerController implements vscode.Disposable {
  private client: LanguageClient | undefined;
  private clientDisposables: vscode.Disposable[] = [];
  private state: ServerState = 'stopped';
  private failed = false;
  /** Whether the current client has been running at least once (crashes restart it). */
  private hasRun = false;
  private stopping = false;
  private readonly restartPolicy = new RestartPolicy();
  /** Serializes start/stop/restart so that two restarts never overlap. */
  private queue: Promise<void> = Promise.resolve();

  constructor(
    private readonly context: vscode.ExtensionContext,
    private readonly output: vscode.OutputChannel,
    private readonly statusItem: vscode.StatusBarItem,
  ) {
    this.setState('stopped');
    statusItem.show();
  }

  start(): Promise<void> {
    return this.enqueue(() => this.doStart());
  }

  stop(): Promise<void> {
    return this.enqueue(() => this.doStop());
  }

  restart(reason: string): Promise<void> {
    return this.enqueue(async () => {
      this.log(`Restarting the server: ${reason}.`);
      await this.doStop();
      this.restartPolicy.reset();
      await this.doStart();
    });
  }

  dispose(): void {
    void this.stop();
  }

  private enqueue(task: () => Promise<void>): Promise<void> {
    const next = this.queue.then(task, task);
    this.queue = next.catch(() => undefined);
    return next;
  }

  private log(line: string): void {
    this.output.appendLine(`[${new Date().toISOString()}] ${line}`);
  }

  private setState(state: ServerState, detail?: string): void {
    this.state = state;
    const p = presentStatus(state, detail);
    this.statusItem.text = p.text;
    this.statusItem.tooltip = p.tooltip;
    this.statusItem.backgroundColor = p.background ? new vscode.ThemeColor(p.background) : undefined;
  }

  private async doStart(): Promise<void> {
    this.failed = false;
    this.setState('starting');

    const config = vscode.workspace.getConfiguration(SECTION);
    const { settings, problems } = readSettings((key) => config.get(key));
    for (const problem of problems) this.log(`Settings: ${problem}`);

    const folders = (vscode.workspace.workspaceFolders ?? []).filter((f) => f.uri.scheme === 'file');
    const needsLookup = !settings.server.command && !settings.server.pythonPath;
    const interpreter = needsLookup ? await activePythonInterpreter(folders[0]?.uri) : undefined;
    const resolution = resolveServerCommand({
      command: settings.server.command,
      pythonPath: settings.server.pythonPath,
      pythonExtensionInterpreter: interpreter,
      workspaceFolders: folders.map((f) => f.uri.fsPath),
      searchWorkspaceVenv: vscode.workspace.isTrusted,
      env: process.env,
      platform: process.platform,
      isExecutable: isExecutableFile,
    });

    if (!resolution.ok) {
      this.reportNotFound(resolution);
      return;
    }
    await this.launch(resolution, initializationOptions(settings));
  }

  private async launch(cmd: ServerCommand, initOptions: object): Promise<void> {
    this.log(`Starting ${formatCommandLine(cmd.command, cmd.args)} (${cmd.description}).`);
    const serverOptions: Executable = {
      command: cmd.command,
      args: cmd.args,
      options: { cwd: cmd.cwd, env: process.env },
    };
    const watcher = vscode.workspace.createFileSystemWatcher('**/{*.gddl,*.urdf,*.xacro,.gddlignore}');
    this.clientDisposables.push(watcher);
    const clientOptions: LanguageClientOptions = {
      documentSelector: [
        { scheme: 'file', language: 'gddl' },
        { scheme: 'untitled', language: 'gddl' },
      ],
      synchronize: { configurationSection: SECTION, fileEvents: watcher },
      initializationOptions: initOptions,
      outputChannel: this.output,
      traceOutputChannel: this.output,
      revealOutputChannelOn: RevealOutputChannelOn.Never,
      errorHandler: this.errorHandler(),
      // Returning false: no extra pop-up from the client; the state becomes "failed".
      initializationFailedHandler: (error) => {
        this.log(`Initialization failed: ${error instanceof Error ? error.message : String(error)}`);
        return false;
      },
      middleware: {
        // `gddl.planGrasp` (code lens / code action): open the results panel on its answer.
        executeCommand: planGraspMiddleware(planUi(this.context.extensionUri, () => this.output.show(true))),
        workspace: {
          configuration: async (params, token, next) => {
            const result = await next(params, token);
            return Array.isArray(result) ? shapeConfigurationResult(params.items, result) : result;
          },
        },
      },
    };

    const client = new LanguageClient(CLIENT_ID, CLIENT_NAME, serverOptions, clientOptions);
    this.hasRun = false;
    this.client = client;
    this.clientDisposables.push(
      client.onDidChangeState((e) => {
        if (client !== this.client) return;
        if (e.newState === State.Starting) this.setState('starting');
        else if (e.newState === State.Running) {
          this.failed = false;
          this.hasRun = true;
          this.setState('running', formatCommandLine(cmd.command, cmd.args));
        }
        else if (this.failed) this.setState('failed');
        else this.setState('stopped');
      }),
    );

    try {
      await client.start();
      this.setState('running', formatCommandLine(cmd.command, cmd.args));
      this.log('The server is running.');
    } catch (err) {
      // vscode-languageclient has already shown "couldn't create connection to server"
      // with a "Go to output" button; add advice only when the program does not exist.
      this.failed = true;
      const message = err instanceof Error ? err.message : String(err);
      this.setState('failed', message);
      this.log(`The server failed to start: ${message}`);
      if (/ENOENT|EACCES/.test(message)) {
        void this.showFailure(`Cannot run the GDDL language server "${cmd.command}" (${cmd.description}).`);
      }
    }
  }

  private errorHandler(): ErrorHandler {
    return {
      error: (_error, _message, count): ErrorHandlerResult =>
        count !== undefined && count <= 3 ? { action: ErrorAction.Continue } : { action: ErrorAction.Shutdown },
      closed: (): CloseHandlerResult => {
        // A server that dies before it ever answered `initialize` is not restarted:
        // the failed start is reported where client.start() rejects.
        if (this.stopping || !this.hasRun) return { action: CloseAction.DoNotRestart, handled: true };
        if (this.restartPolicy.shouldRestart()) {
          this.log('The server process exited; restarting it.');
          return { action: CloseAction.Restart, handled: true };
        }
        this.failed = true;
        this.setState('failed', 'The server crashed repeatedly.');
        this.log('The server process exited 5 times within 3 minutes; it will not be restarted.');
        void this.showFailure('The GDDL language server crashed 5 times in the last 3 minutes and was not restarted.');
        return { action: CloseAction.DoNotRestart, handled: true };
      },
    };
  }

  private async doStop(): Promise<void> {
    const client = this.client;
    this.client = undefined;
    if (client) {
      this.stopping = true;
      try {
        if (client.isRunning()) await client.stop(STOP_TIMEOUT_MS);
      } catch (err) {
        this.log(`Stopping the server: ${err instanceof Error ? err.message : String(err)}`);
      } finally {
        this.stopping = false;
      }
    }
    for (const d of this.clientDisposables.splice(0)) d.dispose();
    if (this.state !== 'failed') this.setState('stopped');
  }

  private reportNotFound(result: ServerNotFound): void {
    this.failed = true;
    this.setState('failed', 'gddl-lsp not found');
    this.log(result.message);
    if (result.searched.length) this.log(`Looked for it at:\n  ${result.searched.join('\n  ')}`);
    void vscode.window.showErrorMessage(result.message, OPEN_SETTINGS, INSTALL_INSTRUCTIONS).then((choice) => {
      if (choice === OPEN_SETTINGS) void this.openSettings();
      else if (choice === INSTALL_INSTRUCTIONS) void this.showInstallInstructions();
    });
  }

  private async showFailure(message: string): Promise<void> {
    const choice = await vscode.window.showErrorMessage(message, SHOW_OUTPUT, OPEN_SETTINGS, RESTART);
    if (choice === SHOW_OUTPUT) this.output.show(true);
    else if (choice === OPEN_SETTINGS) await this.openSettings();
    else if (choice === RESTART) await this.restart('restart requested');
  }

  private async openSettings(): Promise<void> {
    await vscode.commands.executeCommand('workbench.action.openSettings', `@ext:${this.context.extension.id} server`);
  }

  private async showInstallInstructions(): Promise<void> {
    // `vsce package` stores the README as readme.md; a development checkout has README.md.
    const name = ['readme.md', 'README.md'].find((n) => existsSync(join(this.context.extensionPath, n))) ?? 'README.md';
    const readme = vscode.Uri.joinPath(this.context.extensionUri, name);
    try {
      await vscode.commands.executeCommand('markdown.showPreview', readme);
    } catch {
      await vscode.window.showTextDocument(readme);
    }
  }
}

/** *GDDL: Cancel Planning*: the server's `gddl.cancelPlan` for every running plan. */
async function cancelPlanning(): Promise<void> {
  try {
    const answer = (await vscode.commands.executeCommand('gddl.cancelPlan', {})) as { cancelled?: unknown } | undefined;
    const stopped = Array.isArray(answer?.cancelled) ? answer.cancelled.length : 0;
    if (stopped === 0) void vscode.window.showInformationMessage('No plan is running.');
  } catch {
    void vscode.window.showInformationMessage('No plan is running (the GDDL language server is not running).');
  }
}

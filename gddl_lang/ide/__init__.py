"""Editor-independent queries over an `Analysis`: what the language server (and any
other editor integration) asks. Positions are code-point offsets into a file's text;
results are frozen dataclasses. Nothing here knows LSP."""

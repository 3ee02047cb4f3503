# Sourced by the editor test scripts: report_results NAME OUT RC prints the failures and
# the summary line that OUT (written by the editor) ends with; returns 1 on failure.
report_results() {
  local name="$1" out="$2" rc="$3" summary
  if [ ! -s "$out" ]; then
    echo "$name: the editor exited with $rc and wrote no results"
    return 1
  fi
  grep '^not ok' "$out" || true
  summary="$(tail -n 1 "$out")"
  echo "$name: $summary"
  if [ "$rc" -ne 0 ] || ! grep -q ' 0 failed$' <<<"$summary"; then return 1; fi
  return 0
}

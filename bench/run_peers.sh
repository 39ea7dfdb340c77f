#!/usr/bin/env bash
# Peer benchmarks, side by side in one run (issues 3 and 5):
#   Fig. 7 with the delay mismatch: ours (the whole `delaystab simulate` process, hyperfine, and
#   the integration alone, examples/peer_timing.rs) vs jitcdde, at equal error against an
#   independent method-of-steps reference (fig7_reference.py);
#   rightmost roots: ours vs qpmr and a numpy Chebyshev collocation, at equal accuracy;
#   region sweep (plants per second per core), if `delaystab region` exists.
# Writes bench/results/{jitcdde_fig7,roots_peers,ours,process,peers}.json, fig7_reference.csv and
# peers.md, and prints the Markdown table. Needs PyPI only on the first run (bench/setup.sh).
#
# Usage: bench/run_peers.sh            (from anywhere)
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/.." && pwd)"
OUT="$HERE/results"
mkdir -p "$OUT"

for tool in python3 gcc cargo; do
    command -v "$tool" >/dev/null 2>&1 || { echo "error: $tool not found" >&2; exit 1; }
done

"$HERE/setup.sh"
PY="$HERE/.venv/bin/python"

# Older OpenBLAS workarounds slow a current numpy: unset them for the peers' commands only.
PEER_ENV=(env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE)

echo "== building our side (release)" >&2
(cd "$ROOT" && cargo build --release --quiet --example peer_timing --bin delaystab)

command -v hyperfine >/dev/null 2>&1 || { echo "error: hyperfine not found (Debian: apt-get install hyperfine)" >&2; exit 1; }

echo "== Fig. 7 mismatch: independent reference (method of steps, scipy DOP853 rtol 1e-13)" >&2
"${PEER_ENV[@]}" "$PY" "$HERE/fig7_reference.py" --out "$OUT/fig7_reference.csv" --check

echo "== jitcdde: Fig. 7 mismatch (compile, ladder)" >&2
"${PEER_ENV[@]}" "$PY" "$HERE/jitcdde_fig7.py" --reference "$OUT/fig7_reference.csv" >"$OUT/jitcdde_fig7.json"

echo "== qpmr and numpy Chebyshev: rightmost roots" >&2
"${PEER_ENV[@]}" "$PY" "$HERE/roots_peers.py" >"$OUT/roots_peers.json"

echo "== ours: roots and Fig. 7" >&2
TOLS=()
PTOLS=()
for p in 4 5 6 7 8 9 10; do TOLS+=(--tol "1e-$p:1e-$((p + 3))"); PTOLS+=("1e-$p:1e-$((p + 3))"); done
(cd "$ROOT" && ./target/release/examples/peer_timing --reference "$OUT/fig7_reference.csv" "${TOLS[@]}") >"$OUT/ours.json"

echo "== ours: whole delaystab simulate process (hyperfine)" >&2
"$PY" "$HERE/process_fig7.py" "$ROOT/target/release/delaystab" "$OUT/fig7_reference.csv" "${PTOLS[@]}" >"$OUT/process.json"

REGION_JSON="$OUT/region.json"
rm -f "$REGION_JSON"
BIN="$ROOT/target/release/delaystab"
if "$BIN" region --help >/dev/null 2>&1; then
    echo "== ours: region sweep 200 x 200" >&2
    TMPD="$(mktemp -d)"
    CMD=(region --zeta 0.2:1.5:200 --wn-over-a 1.5:20:200 --out "$TMPD")
    T0="$(date +%s.%N)"
    "$BIN" "${CMD[@]}" >/dev/null
    T1="$(date +%s.%N)"
    rm -rf "$TMPD"
    "$PY" - "$T0" "$T1" "$REGION_JSON" "delaystab ${CMD[*]:0:5} --out DIR" <<'PYEOF'
import json, os, sys
t0, t1, path, cmd = float(sys.argv[1]), float(sys.argv[2]), sys.argv[3], sys.argv[4]
json.dump({"points": 200 * 200, "wall_s": t1 - t0, "cores": os.cpu_count(), "command": cmd}, open(path, "w"))
PYEOF
else
    echo "== region sweep skipped: \`delaystab region\` does not exist yet" >&2
fi

"$PY" "$HERE/combine.py" "$OUT/jitcdde_fig7.json" "$OUT/roots_peers.json" "$OUT/ours.json" "$OUT/process.json" "$REGION_JSON" | tee "$OUT/peers.md"
echo >&2
echo "wrote $OUT/peers.json and $OUT/peers.md" >&2

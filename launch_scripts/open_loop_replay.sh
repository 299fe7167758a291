#!/usr/bin/env bash
# Open-loop replay of a manoeuvre (bag or t,sl,bl,se,be CSV) into the plant, recorded (and
# scored against a reference).
#   open_loop_replay.sh [-m MODEL] [-f FILE] [-o OUT_BAG] [-r REFERENCE] [-t T_END] [-w]
# Default: simulated time in lockstep (exact, deterministic). -w: wall clock (the replay
# plays at its recorded timing into a real-time plant; on a loaded machine expect timing
# jitter in the result).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
source "$here/env.sh"
source "$here/_suite.sh"
model=M0 file="$here/manoeuvres/reference_clutch_cycle.csv" out="" reference="" t_end="" wall=0
while getopts "m:f:o:r:t:w" opt; do
  case "$opt" in
    m) model="$OPTARG" ;; f) file="$OPTARG" ;; o) out="$OPTARG" ;; r) reference="$OPTARG" ;;
    t) t_end="$OPTARG" ;; w) wall=1 ;;
    *) echo "usage: $0 [-m MODEL] [-f FILE] [-o OUT] [-r REF] [-t T_END] [-w]" >&2; exit 2 ;;
  esac
done
if [ -z "$t_end" ]; then
  t_end="$(python -c 'import sys; from epc_ros.nodes.replay import load_recording
s, _ = load_recording(sys.argv[1]); print(max(x.t[-1] for x in s.values()))' "$file")"
fi
t_end="$(printf "%.6f" "$t_end")"  # a double parameter: 2 would be an integer
[ -n "$out" ] || out="out/replay_${model}_$(date +%Y%m%d_%H%M%S)"
mkdir -p "$(dirname "$out")"
ref_args=()
[ -z "$reference" ] || ref_args=(-p reference_bag:="$reference")
echo "open loop: $model <- $file, domain $ROS_DOMAIN_ID -> $out" >&2
if [ "$wall" = 1 ]; then
  start evaluator -p bag:="$out" -p overwrite:=true "${ref_args[@]}"
  evaluator=${_epc_pids[-1]}
  start plant -p model:="$model"
  start replay -p file:="$file" -p t_end:="$t_end" -p wait_for_subscribers:=2
  replay=${_epc_pids[-1]}
  wait "$replay"
  sleep 0.5
  kill -INT "$evaluator"
  wait "$evaluator" || true
else
  start evaluator -p bag:="$out" -p overwrite:=true -p use_sim_time:=true "${ref_args[@]}"
  evaluator=${_epc_pids[-1]}
  start replay -p file:="$file" -p lockstep:=true -p t_end:="$t_end"
  replay=${_epc_pids[-1]}
  start plant -p model:="$model" -p clock_mode:=sim -p lockstep:=true -p t_end:="$t_end" \
    -p wait_for_subscribers:=2 -p start_delay:=1.5
  wait "$replay"  # exits after answering the last step
  sleep 0.5
  kill -INT "$evaluator"
  wait "$evaluator" || true
fi
stop_all
cat "$out.json"

#!/usr/bin/env bash
# Closed-loop manoeuvre, recorded and scored.
#   closed_loop.sh [-m MODEL] [-p PROFILE.csv] [-o OUT_BAG] [-r REFERENCE (bag or CSV)] [-t T_END] [-w]
# Default: simulated time in lockstep (deterministic). -w: real time on the wall clock: plant
# (1 kHz), controller, set-point replay and evaluator as four processes; ends after the
# profile; the report gives the tracking error measured on the recording.
# Plant (clock_mode sim, lockstep), controller (lockstep) and replay of the x_ref profile
# (lockstep) composed in one process (epc-loop), evaluator (sim time, count stamps) beside. Ends when the evaluator has recorded
# T_END (default: the profile's end); prints the evaluator's report and, with -r, writes
# OUT_BAG.png (set-point, position, pressure, valve commands against the reference) and its path.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
source "$here/env.sh"
source "$here/_suite.sh"
model=M0 profile="$here/manoeuvres/clutch_engagement.csv" out="" reference="" t_end="" wall=0
while getopts "m:p:o:r:t:w" opt; do
  case "$opt" in
    m) model="$OPTARG" ;; p) profile="$OPTARG" ;; o) out="$OPTARG" ;; r) reference="$OPTARG" ;;
    t) t_end="$OPTARG" ;; w) wall=1 ;;
    *) echo "usage: $0 [-m MODEL] [-p PROFILE] [-o OUT] [-r REF] [-t T_END] [-w]" >&2; exit 2 ;;
  esac
done
[ -n "$t_end" ] || t_end="$(tail -n 1 "$profile" | cut -d, -f1)"
t_end="$(printf "%.6f" "$t_end")"  # a double parameter: 2 would be an integer
[ -n "$out" ] || out="out/closed_loop_${model}_$(date +%Y%m%d_%H%M%S)"
mkdir -p "$(dirname "$out")"
ref_args=()
[ -z "$reference" ] || ref_args=(-p reference_bag:="$reference")
echo "closed loop: $model, $(basename "$profile"), $t_end s, $([ "$wall" = 1 ] && echo "real time" || echo lockstep), domain $ROS_DOMAIN_ID -> $out" >&2
if [ "$wall" = 1 ]; then
  start evaluator -p bag:="$out" -p overwrite:=true "${ref_args[@]}"
  evaluator=${_epc_pids[-1]}
  start controller
  start plant -p model:="$model" -p wait_for_subscribers:=3 -p start_delay:=1.5  # evaluator, controller, replay
  start replay -p file:="$profile" -p t_end:="$t_end" -p wait_for_subscribers:=2 -p wait_for_plant:=true
  replay=${_epc_pids[-1]}
  wait "$replay"  # plays the profile at its timing, exits after its end
  sleep 0.5
  kill -INT "$evaluator"
  wait "$evaluator" || true
else
  start evaluator -p bag:="$out" -p overwrite:=true -p use_sim_time:=true -p stamp_inputs:=count \
    "${ref_args[@]}" -p duration:="$t_end"
  evaluator=${_epc_pids[-1]}
  # plant, controller and replay in one process (epc-loop: one executor, messages between them
  # delivered in-process); each keeps its node name, parameters and topics
  start loop -p lockstep:=true -p model:="$model" -p clock_mode:=sim -p t_end:="$t_end" \
    -p file:="$profile" -p wait_for_subscribers:=3 -p start_delay:=1.5
  wait "$evaluator"
fi
stop_all
cat "$out.json"
if [ -n "$reference" ]; then  # the picture: reference against the recording, and the difference
  epc-eval --reference "$reference" --candidate "$out" --plot "$out.png" > /dev/null  # prints its path
fi

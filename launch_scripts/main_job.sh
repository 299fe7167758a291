#!/usr/bin/env bash
# The main job (ROS 2 suite): set up if needed, then the closed-loop clutch manoeuvre
# (clutch_engagement, 2.2 s) on the default model M0 in simulated time: plant, controller,
# set-point replay and recorder as ROS 2 nodes on a loopback domain. The recording
# (out/closed_loop_M0, rosbag2 MCAP) is scored (eq. 33-34) against the offline closed loop
# of the same controller and model (epc-closed-loop), so chi ~ 0 says the ROS loop
# reproduces the design; the report (out/closed_loop_M0.json) also gives the set-point
# tracking error measured on the recording itself. The picture beside it,
# out/closed_loop_M0.png (its path printed last): set-point, x_pst, p_ch, their differences
# from the offline loop and the valve commands over time.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
"$here/bootstrap.sh"
source "$here/env.sh"
cd "$here/.."
mkdir -p out
epc-closed-loop --model M0 --no-step --out out/closed_loop_M0_offline.csv
"$here/closed_loop.sh" -m M0 -p "$here/manoeuvres/clutch_engagement.csv" -o out/closed_loop_M0 \
  -r out/closed_loop_M0_offline.csv

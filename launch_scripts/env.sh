# Source me: the environment every epc_ros process runs in on these machines.
# DDS stays on loopback; the domain id is explicit (override ROS_DOMAIN_ID to run beside others).
_epc_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-42}"
export AMENT_PREFIX_PATH="$_epc_root/.venv${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
export PATH="$_epc_root/.venv/bin:$PATH"
export MPLBACKEND=Agg
unset _epc_root

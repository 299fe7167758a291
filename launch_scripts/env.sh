# Source me: the environment every epc_ros process runs in on these machines.
# DDS stays on loopback; the domain id is explicit (override ROS_DOMAIN_ID to run beside others).
# EPC_ROS_DISTRO picks the ROS 2 distribution: kilted (default, .venv) or jazzy (.venv-jazzy).
_epc_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export EPC_ROS_DISTRO="${EPC_ROS_DISTRO:-kilted}"
case "$EPC_ROS_DISTRO" in
  kilted) export EPC_ROS_VENV="$_epc_root/.venv" ;;
  jazzy) export EPC_ROS_VENV="$_epc_root/.venv-jazzy" ;;
  *) echo "env.sh: EPC_ROS_DISTRO must be kilted or jazzy, not '$EPC_ROS_DISTRO'" >&2; unset _epc_root; return 2 ;;
esac
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-42}"
export AMENT_PREFIX_PATH="$EPC_ROS_VENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
export PATH="$EPC_ROS_VENV/bin:$PATH"
export MPLBACKEND=Agg
unset _epc_root

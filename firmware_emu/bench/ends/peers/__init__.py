"""The far ends of the radio and camera lines in one process: the slot both kinds of peer plug
into (slot.py), the scripted peer of `[[script]]` (scripted.py), the ground station's core
(ground_station.py) with its scripted operator (operator.py), and the names `--peer` takes
(registry.py)."""
from firmware_emu.bench.ends.peers.scripted import ScriptedPeer, script_from_scenario
from firmware_emu.bench.ends.peers.base import GroundPeer
from firmware_emu.bench.ends.peers.slot import PeerSlot

__all__ = ["GroundPeer", "PeerSlot", "ScriptedPeer", "script_from_scenario"]

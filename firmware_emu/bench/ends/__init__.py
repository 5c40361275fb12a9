"""What the bench's kernel connects: the board, the plant, the GPS source, the ptys, the peers.

  board_base.py        Board: what the bench asks of a board, with defaults
  board_assembly.py    GondolaBoard: the gondola's devices and firmware wired by board.py
  plant_driver.py      InProcessPlant, PtyPlant (python -m plant serve over a pty), PlantLinkClient
  hil_gps.py           --gps FILE (UBX replay) | PORT (a real receiver)
  pty_port.py          PtyPort: a raw pty that survives its peer closing it (and can hang up)
  port_disconnects.py  serve --disconnect: the ptys hung up and reopened on virtual time
  peers/               GroundPeer (base), PeerSlot, ScriptedPeer, GroundStationPeer, registry
"""

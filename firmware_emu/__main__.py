"""`python -m firmware_emu ...` is `airship-emu ...` (firmware_emu/cli.py)."""
import sys

from firmware_emu.cli import main     # a light import: cli.main catches a Ctrl-C from here on

sys.exit(main())

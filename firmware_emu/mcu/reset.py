"""Resets and the watchdog (DS70135 sec 20): POR, BOR, MCLR, the RESET instruction, WDT time-out.

Every reset puts every SFR and peripheral back to its reset state and restarts the firmware's main
after `startup_delay_cycles` (0 by default: the power-up timer and oscillator start-up are fuse
settings this model leaves out). RCON records the cause: POR sets POR and BOR (and clears the
rest); the others set their bit (BOR, SWR, EXTR, WDTO) and keep the sticky bits firmware has not
cleared (a brown-out leaves POR as it was: the dsPIC30F family reference's RCON table, sec 8).
The WDT runs when the FWDTEN fuse (`wdt_enabled`) or RCON.SWDTEN is set; CLRWDT restarts it;
its time-out is `wdt_period_s` (nominal 2 ms LPRC period x the FWPSA/FWPSB prescalers; the erased
fuses give 512 x 16 -> 16.384 s).
"""
RCON_BITS = {"POR": 1 << 0, "BOR": 1 << 1, "WDTO": 1 << 4, "SWDTEN": 1 << 5, "SWR": 1 << 6, "EXTR": 1 << 7}
CAUSES = ("POR", "BOR", "SWR", "WDT", "MCLR")


class ResetController:
    def __init__(self, sched, sfr, wdt_enabled=False, wdt_period_s=16.384, fcy_hz=7_372_800):
        if wdt_period_s <= 0:
            raise ValueError(f"wdt_period_s: expected a positive number of seconds, got {wdt_period_s!r}")
        self.sched = sched
        self.sfr = sfr
        self.wdt_enabled_fuse = wdt_enabled
        self.wdt_period_cycles = round(wdt_period_s * fcy_hz)
        self.on_timeout = None
        self.counts = {c: 0 for c in CAUSES}
        self._wdt_h = None
        sfr.own("RCON", write=self._write_rcon)

    def _write_rcon(self, v):
        self.sfr.poke("RCON", v & self.sfr.specs["RCON"].write_mask)
        self.rearm_wdt()

    @property
    def wdt_running(self):
        return self.wdt_enabled_fuse or bool(self.sfr.values["RCON"] & RCON_BITS["SWDTEN"])

    def rearm_wdt(self):
        if self._wdt_h is not None:
            self._wdt_h.cancel()
            self._wdt_h = None
        # wdt_running, inline: CLRWDT runs at every pass of a firmware's main loop
        if self.wdt_enabled_fuse or self.sfr.values["RCON"] & RCON_BITS["SWDTEN"]:
            self._wdt_h = self.sched.after(self.wdt_period_cycles, self._timeout)

    def _timeout(self):
        self._wdt_h = None
        self.on_timeout()

    def record(self, cause, rcon_before):
        """RCON after a reset of `cause`."""
        if cause not in CAUSES:
            raise ValueError(f"reset cause must be one of {CAUSES}, got {cause!r}")
        self.counts[cause] += 1
        if cause == "POR":
            rcon = RCON_BITS["POR"] | RCON_BITS["BOR"]
        else:
            keep = rcon_before & ~RCON_BITS["SWDTEN"]   # SWDTEN is a control bit: reset clears it
            rcon = keep | {"BOR": RCON_BITS["BOR"], "SWR": RCON_BITS["SWR"], "WDT": RCON_BITS["WDTO"],
                           "MCLR": RCON_BITS["EXTR"]}[cause]
        self.sfr.poke("RCON", rcon)

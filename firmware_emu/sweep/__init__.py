"""Envelope sweeps: many closed-loop flights over parameter axes, on a local process pool or a
Dask cluster (docs/sweeps.md).

    spec.py     the spec file: parsing, every check before a flight (SpecError, exit 2)
    points.py   the grid or the sample, linked keys, the resume key of each flight
    flight.py   one flight in the worker's process: fly(...) -> metrics (or the error)
    metrics.py  what a row records, read from the flight's summary and saturation record
    engine.py   LocalEngine (concurrent.futures) and DaskEngine (dask.distributed)
    journal.py  DIR/rows.jsonl: every finished row at once; --resume reads it
    runner.py   run_sweep: fly what is missing, keep each row, write the table and plots
    results.py  results.csv and results.parquet
    plots.py    envelope maps and metrics against each axis; least.py: [report] least
    command.py  `airship-emu sweep`
    specs/      built-in specs (`--builtin NAME`) and the scenarios they fly
"""

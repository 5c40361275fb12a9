"""The fault campaign, `airship-emu faults` (docs/faults.md "Fault campaign"): a matrix of fault
rows, each a full closed-loop flight of a base scenario with one fault switched on mid-flight
and off again, judged against the fault-free flight of the same base.

  matrix.py       the matrix files ([[row]]) and their checks; matrix*.toml: the built-in matrix
  flight.py       one row's flight in a worker, watched (the record the verdicts read)
  verdicts.py     survived, motors safe, corrupt packets acted on, detected, recovered: pure
                  functions of the recorded series
  runner.py       the reference and the rows on the sweep's local pool (--jobs), judged
  report.py       faults.csv, faults.md, summary.json
  command.py      the command line's side

(Nothing is imported here: the command line builds its parser without loading the bench.)
"""

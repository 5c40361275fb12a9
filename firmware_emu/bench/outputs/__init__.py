"""What the bench writes and the commands that write it.

  summary.py       ErrorStats and the summary.json tables
  truth_record.py  truth.csv, streamed
  truth_plot.py    truth_vs_reference.png from truth.csv
  output_paths.py  every output path checked before --out is touched
  stop_signals.py  Ctrl-C and SIGTERM as a stop request
  run.py           airship-emu run
  serve.py         airship-emu serve (PtyGround)
"""

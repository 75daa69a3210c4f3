"""sphns_tools: the plotting and validation tools of sphns.

Each module is a command, run either as a module or as a file, with Debian's Python
(/usr/bin/python3: NumPy, matplotlib):

  PYTHONPATH=tools /usr/bin/python3 -m sphns_tools.plot_study DIR
  /usr/bin/python3 tools/sphns_tools/plot_study.py DIR

- plot_study: fig13.png and fig14.png from a study's study.csv (`sphns study` runs it);
- plot_dam_break_front: the surge front of dam-break runs against the experiments
  (validation/experiments), `sphns run` runs it after a dam break;
- validate_taylor_green, validate_poiseuille, validate_still_tank, validate_dam_break_pressure:
  the validation reports of docs/validation.md from runs of validation/cases/*.toml;
- common: what they share (reading the run's files, tables, plots, user errors as exit 2).

Their tests: tools/tests (pytest, registered with CTest as python.tools).
"""

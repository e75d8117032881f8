"""Figures, videos and the HTML report, drawn from the experiment store.

matplotlib, Pillow and imageio-ffmpeg (the ``[report]`` extra) are imported only
inside the functions that draw or encode, so importing this package is cheap.

- :mod:`gaitopt.report.data`: experiments and runs read from the store, Table II,
  stored gaits to replay;
- :mod:`gaitopt.report.stats`: pairwise Mann-Whitney U tests with effect sizes;
- :mod:`gaitopt.report.phase`: the traces of Fig. 1 from a simulated trial;
- :mod:`gaitopt.report.figures`: the paper's figures as PNGs;
- :mod:`gaitopt.report.robot_plot`: Fig. 5 of a robot run (``gaitopt robot status``);
- :mod:`gaitopt.report.video`: a trial filmed offscreen (its parts: ``film_settings``,
  ``filmer``, ``film_model``, ``overlay``), :mod:`gaitopt.report.viewer`: or shown in
  MuJoCo's viewer;
- :mod:`gaitopt.report.html`: one self-contained page per experiment (its parts:
  ``html_parts``, ``page_results``, ``page_best``);
- ``gaitopt findings`` (docs/reproduction.md): :mod:`gaitopt.report.findings` (the
  paper's findings, one verdict each, the findings themselves in
  :mod:`gaitopt.report.paper_findings`; Sec. VIII-C's every-set table),
  :mod:`gaitopt.report.moves` (where the search moved each parameter),
  :mod:`gaitopt.report.costs` (what each run cost),
  :mod:`gaitopt.report.team` (which method a team should use),
  :mod:`gaitopt.report.replicates` (one configuration run twice, a control),
  :mod:`gaitopt.report.confirm` (race-cma's lead on episodes of its own) and
  :mod:`gaitopt.report.calibration` (whether race-cma's standard error is honest).
"""

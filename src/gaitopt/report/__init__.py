"""Figures, videos and the HTML report, drawn from the experiment store.

matplotlib, Pillow and imageio-ffmpeg (the ``[report]`` extra) are imported only
inside the functions that draw or encode, so importing this package is cheap.

- :mod:`gaitopt.report.data`: experiments and runs read from the store, Table II,
  stored gaits to replay;
- :mod:`gaitopt.report.stats`: pairwise Mann-Whitney U tests with effect sizes;
- :mod:`gaitopt.report.phase`: the traces of Fig. 1 from a simulated trial;
- :mod:`gaitopt.report.figures`: the paper's figures as PNGs;
- :mod:`gaitopt.report.video`: a trial filmed offscreen, or in MuJoCo's viewer;
- :mod:`gaitopt.report.html`: one self-contained page per experiment.
"""

"""What the command line calls that spans the package's parts: ``demo`` (synth, run, report),
``fit_fusion`` (a run's tables to detector parameters), ``info`` (a recording's streams) and
``verify`` (an output against its input). ``cli`` stays a thin front over these."""

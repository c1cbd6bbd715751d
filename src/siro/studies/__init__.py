"""Studies: applications on top of the core library, each with its computation, figures and report."""

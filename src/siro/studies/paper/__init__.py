"""The paper's dynamic study (``siro paper``): runs, claims, figures and report."""

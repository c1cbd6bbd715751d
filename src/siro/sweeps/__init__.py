"""Batch infrastructure: SPEC files, the checkpointed store, the runner and its backends."""

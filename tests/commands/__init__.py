"""Tests of the command groups in siro.commands."""

"""Chaos indicators, sweeps and long streamed runs."""

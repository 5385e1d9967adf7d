"""Chaos indicators, sweeps and long streamed runs, and the Lyapunov spectrum of the map."""

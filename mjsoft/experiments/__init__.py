"""Runs that produce data or figures on the simulated arms: pressure sweeps (`sweeps`), the 004
hydrodynamics experiment (the package `hydro`), and what a run will write, said up front
(`log_budget`)."""

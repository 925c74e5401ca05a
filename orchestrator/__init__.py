"""SiLa's orchestrator: CLI, sweep specs, Ray/Optuna execution, results and recordings."""

"""How the project checks itself: the replay validation and the benchmarks
(cases/validation/README.md)."""

"""Configuration files: ``default.yaml`` holds every tunable of corral."""

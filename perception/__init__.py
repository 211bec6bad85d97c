"""Frame sources, the detector, the floor fit, calibration and geometry."""

"""The embedded simulated world: robot, camera, myRIO endpoint, faults and the bound."""

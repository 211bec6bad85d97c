"""The myRIO frame codec, the TCP client and the stub."""

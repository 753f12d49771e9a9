"""The PC side of the controller: wire protocol, serial client, port scan."""

"""The compiler: names, types, static analysis, and the FSA IR with its writers."""

"""The mission language: grammar, parser, AST, imports and the pretty-printer."""

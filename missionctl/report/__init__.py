"""Event sinks: the JSONL log, the run summary, the live view and the plots."""

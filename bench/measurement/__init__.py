"""What a benchmark measures with: a fresh child process per measurement, and its peak resident memory."""

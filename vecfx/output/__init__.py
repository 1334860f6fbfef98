"""Output: frame sequences (naming, atomic writes, resume, parallel), sheets, video."""

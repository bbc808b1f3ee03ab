"""Plot series for the page: bounded buffers of (time, value) with a sequence number, so
each connected page receives only the samples it has not had yet."""
from __future__ import annotations

import threading
from collections import deque
from typing import Dict, List, Tuple

Key = Tuple[str, str]     # (topic, field)


class SeriesStore:
    def __init__(self, max_samples: int = 6000, max_series: int = 12):
        self.max_samples = max_samples
        self.max_series = max_series
        self.lock = threading.Lock()
        self.data: Dict[Key, deque] = {}
        self.seq = 0

    def ensure(self, key: Key) -> bool:
        """Start keeping ``key``; False when the store is full."""
        with self.lock:
            if key in self.data:
                return True
            if len(self.data) >= self.max_series:
                return False
            self.data[key] = deque(maxlen=self.max_samples)
            return True

    def keys(self) -> List[Key]:
        with self.lock:
            return list(self.data)

    def add(self, key: Key, t: float, value: float) -> None:
        with self.lock:
            buf = self.data.get(key)
            if buf is None:
                return
            self.seq += 1
            buf.append((self.seq, t, value))

    def since(self, cursor: int) -> Tuple[int, Dict[str, List[List[float]]]]:
        """Samples with seq > cursor: (new cursor, {"topic/field": [[t, v], ...]})."""
        out: Dict[str, List[List[float]]] = {}
        with self.lock:
            for (topic, field), buf in self.data.items():
                rows = [[t, v] for s, t, v in buf if s > cursor]
                if rows:
                    out[f"{topic}/{field}"] = rows
            return self.seq, out

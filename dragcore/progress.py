"""Progress lines with a measured ETA (stdlib only: the YADE scenes and the tests import it)."""
import time


class Progress:
    """Console progress lines: at most one every `every` seconds of wall time.

    The ETA is the remaining fraction over the rate measured in the last `window` seconds of
    this stage (the early steps of a drag run, with few contacts, are faster than the rest),
    "unknown" until the stage has run `min_rate_s`. A stage that ends on convergence, not at a
    known step (known_end=False: the bed's pour and compaction), prints no ETA at all."""

    def __init__(self, label, every=10.0, known_end=True, window=120.0, min_rate_s=5.0):
        self.label, self.every, self.t0, self.last = label, every, time.time(), 0.0
        self.known_end, self.window, self.min_rate_s = known_end, window, min_rate_s
        self.hist = [(self.t0, 0.0)]

    def eta(self, now, fraction):
        """Seconds to the end at the recent rate, None while there is no rate yet."""
        self.hist.append((now, fraction))
        while len(self.hist) > 2 and now - self.hist[1][0] > self.window:
            self.hist.pop(0)
        t_a, f_a = self.hist[0]
        if now - self.t0 < self.min_rate_s or fraction <= f_a:
            return None
        return (1.0 - fraction) * (now - t_a) / (fraction - f_a)

    def __call__(self, fraction, text, force=False):
        now = time.time()
        eta = self.eta(now, fraction) if self.known_end else None
        if not force and now - self.last < self.every:
            return
        self.last = now
        el = now - self.t0
        if self.known_end:
            tail = f"ETA {eta:6.0f} s" if eta is not None else "ETA unknown"
            print(f"[{self.label}] {100 * fraction:5.1f} %  {text}  elapsed {el:6.0f} s  {tail}", flush=True)
        else:
            print(f"[{self.label}] {text}  elapsed {el:6.0f} s  (ends at the steady state; no ETA)", flush=True)

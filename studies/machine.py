"""The machine a study ran on (CPU, cores, memory, host, OS, the solver packages): written beside
every study's results, so that a time is never quoted without the machine that made it."""
import os
import platform
import subprocess


def machine():
    cpu = "unknown"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    mem = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2 ** 30
    yade = subprocess.run(["dpkg-query", "-W", "-f=${Version}", "yade"], capture_output=True, text=True).stdout
    lig = subprocess.run(["dpkg-query", "-W", "-f=${Version}", "liggghts"], capture_output=True, text=True).stdout
    return {"cpu": cpu, "cores": os.cpu_count(), "memory_GiB": round(mem, 1), "host": platform.node(),
            "os": platform.platform(), "yade": yade or "unknown", "liggghts": lig or "unknown"}

"""benchmarks/bench_checksum_strength.py measures what docs/protocol.md section 10 claims it does.

The benchmark runs here with a few thousand trials (its counts are not checked: too few trials to
mean anything); what is checked is which cells it measures, so the doc's "bursts of 2 .. 16
bits" cannot again rest on a run that skipped some of those lengths.
"""
import pathlib
import re
import subprocess
import sys

BENCH = pathlib.Path(__file__).resolve().parents[2] / "benchmarks" / "bench_checksum_strength.py"
CLAIMED_BURSTS = list(range(2, 17)) + [17, 24]


def burst_rows(output: str) -> list[tuple[str, int]]:
    """(packet, b) of every row of the benchmark's section 2 (the burst table)."""
    section = output.split("\n2. Bursts", 1)[1].split("\n\n", 1)[0]
    return [(m[1], int(m[2])) for m in re.finditer(r"^(IMU|MOTORS)\s+(\d+)\s", section, flags=re.M)]


def test_the_benchmark_measures_every_burst_length_from_2_to_16_and_17_and_24_on_both_packets():
    r = subprocess.run([sys.executable, str(BENCH), "--trials", "2000", "--burst-trials", "2000"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    rows = burst_rows(r.stdout)
    assert rows == [(p, b) for p in ("IMU", "MOTORS") for b in CLAIMED_BURSTS]
    # section 4, the cost figures protocol.md section 9 quotes: one row per frame size, each a
    # positive time for both codes (the times themselves are the machine's, not checked)
    cost = r.stdout.split("\n4. Cost per frame", 1)[1].split("\n\n", 1)[0]
    rows_cost = re.findall(r"^\s+(\d+)\s+([\d.]+)\s+([\d.]+)\s+([\d.]+)$", cost, flags=re.M)
    assert [int(row[0]) for row in rows_cost] == [32, 249]
    assert all(float(x) > 0 for row in rows_cost for x in row[1:3])


def test_protocol_md_section_10_shows_the_burst_row_of_every_length_it_claims():
    doc = (BENCH.parents[1] / "docs" / "protocol.md").read_text()
    section_10 = doc.split("## 10. How strong is Fletcher-8?", 1)[1].split("\n## 11.", 1)[0]
    assert "Bursts of every length from 2 to 16 bits" in section_10
    assert burst_rows(section_10) == [(p, b) for p in ("IMU", "MOTORS") for b in CLAIMED_BURSTS]

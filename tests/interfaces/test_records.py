"""The lockstep records that carry several slots (hdrl_interfaces.records.SlotBatch), as properties:
whatever the slots and values, a record decodes to exactly what was encoded, by its schema and by its
label alone, and it carries the slots one after another."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from hdrl_interfaces.records import HEADER, field_schemas, read_record

# every float64 bit pattern that is a number or an infinity (NaN payloads aside, they must survive too)
FLOATS = st.floats(allow_nan=True, allow_infinity=True, width=64)


@settings(max_examples=60, deadline=None)
@given(kind=st.sampled_from(["channel", "split", "slot"]), nodes=st.integers(1, 9), slots=st.integers(1, 6),
       data=st.data())
def test_a_slot_batch_decodes_to_what_was_encoded_bit_for_bit(kind, nodes, slots, data):
    batch = field_schemas(nodes, 2, 16)[kind]
    rows = []
    for _ in range(slots):
        row = {}
        for f in batch.per_slot:
            values = data.draw(st.lists(FLOATS, min_size=f.size, max_size=f.size))
            row[f.name] = np.array(values) if f.vector else values[0]
        rows.append(row)
    once = {f.name: float(data.draw(st.integers(0, 15))) for f in batch.once}
    header = [12345.0, 7.0, 1e9, 3.0, float(4 - slots) if slots <= 4 else 0.0]
    msg = batch.encode(header, rows, **once)

    rec, got = batch.decode(msg)
    assert rec["slots"] == slots and len(got) == slots
    assert [r["slot"] for r in got] == [header[4] + j for j in range(slots)]  # the header names the first
    by_label = batch.rows(read_record(msg)[1])
    for want, a, b in zip(rows, got, by_label):
        for f in batch.per_slot:
            bits = np.asarray(want[f.name], dtype=np.float64).tobytes()
            assert np.asarray(a[f.name]).tobytes() == bits and np.asarray(b[f.name]).tobytes() == bits
        assert all(a[k] == v for k, v in once.items())
    # slot after slot: the first per-slot field's values of slot j start at j * size
    first = batch.per_slot[0]
    start = len(HEADER) + len(batch.once) + 1
    flat = np.frombuffer(msg.data, dtype=np.float64)[start: start + first.size * slots]
    stacked = np.concatenate([np.asarray(r[first.name], dtype=np.float64).reshape(-1) for r in rows])
    assert flat.tobytes() == stacked.tobytes()

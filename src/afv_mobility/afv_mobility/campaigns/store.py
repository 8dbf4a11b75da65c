"""The campaign's results directory: one Parquet part per finished batch, then the table.

    OUT/parts/part-<hash>.parquet   one per batch, written as the batch finishes
    OUT/results.parquet             the table: the grid's cases, in grid order
    OUT/mobility_map.png            limiting speed vs roughness (when limits were asked)

A part is written to a temporary name and renamed (atomic on POSIX), so a kill leaves no
partial part, only a ``.tmp`` that the next run removes; what a kill loses is the batches
that were running. A case counts as done when its key (a hash of the case, see
:meth:`~afv_mobility.campaigns.spec.SweepCase.key`) is in a part: a resumed or enlarged campaign
runs only the others; a changed case (another seat, scan, run setting) has another key.
"""
from __future__ import annotations

import hashlib
import os
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

from .evaluate import SCHEMA, rows_table
from .spec import CampaignError

PARTS = 'parts'
TABLE = 'results.parquet'
MAP = 'mobility_map.png'


class ResultStore:
    """The parts of ``root`` (made if missing)."""

    def __init__(self, root: str | Path) -> None:
        self.root = Path(root)
        self.parts = self.root / PARTS
        try:
            self.parts.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise CampaignError(f'--out: cannot make the results directory {self.root} '
                                f'({exc.strerror or exc})') from None
        for stale in self.parts.glob('*.tmp'):
            stale.unlink(missing_ok=True)

    def done(self) -> pa.Table:
        """Every row in the parts (a case that appears twice keeps its first row)."""
        files = sorted(self.parts.glob('part-*.parquet'))
        if not files:
            return SCHEMA.empty_table()
        tables = []
        for file in files:
            try:
                tables.append(pq.read_table(file, schema=SCHEMA))
            except (OSError, pa.ArrowInvalid) as exc:
                raise CampaignError(f'{file}: not a readable part of this campaign ({exc}); '
                                    'delete it to run its cases again') from None
        return pa.concat_tables(tables)

    def done_keys(self) -> set[str]:
        return set(self.done().column('case_key').to_pylist())

    def write_part(self, rows: list[dict]) -> Path:
        table = rows_table(rows)
        digest = hashlib.sha256(''.join(table.column('case_key').to_pylist()).encode())
        path = self.parts / f'part-{digest.hexdigest()[:16]}.parquet'
        tmp = path.with_name(path.name + '.tmp')
        pq.write_table(table, tmp)
        os.replace(tmp, path)
        return path

    def write_table(self, keys_in_order: list[str]) -> tuple[Path, pa.Table]:
        """``results.parquet``: the rows of ``keys_in_order`` (the grid), in that order."""
        done = self.done()
        first: dict[str, int] = {}
        for i, key in enumerate(done.column('case_key').to_pylist()):
            first.setdefault(key, i)
        missing = [key for key in keys_in_order if key not in first]
        if missing:
            raise CampaignError(f'{self.root}: {len(missing)} case(s) have no result yet; run '
                                'the campaign again to finish them')
        table = done.take([first[key] for key in keys_in_order])
        # The index is the place in *this* grid (a part may come from an earlier, other grid).
        table = table.set_column(table.schema.get_field_index('case_index'), 'case_index',
                                 pa.array(range(len(keys_in_order)), pa.int64()))
        path = self.root / TABLE
        tmp = path.with_name(path.name + '.tmp')
        pq.write_table(table, tmp)
        os.replace(tmp, path)
        return path, table

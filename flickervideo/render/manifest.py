"""The manifest of a render: ``run.json``, ``rois.json`` and ``groundtruth.csv``, as a writer.

Exports :class:`ManifestWriter`. It receives every frame's exact ROI means like any writer
receives its planes, and on :meth:`~ManifestWriter.close` writes the records; each part of
``run.json`` comes from the stage that knows it: the resolved scene, the camera's timing, each
writer's description of its output, the imaging's signal unit and own sections, the ground
truth of every ROI (the statistics and metrics of its exact series over the measured frames),
and ``notes``: what the scene changed from its file (a shortened render's measurement settings,
also in ``rois.json``, where ``measure`` finds them), ROIs without a single frequency, and ROIs
whose references make FDI undefined or MMP low (:func:`~flickervideo.metrics.fit_notes`).
"""

from __future__ import annotations

import csv
import math
import re
from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from ..io.outkind import OutputKind
from ..io.provenance import provenance, write_json
from ..io.writers import WRITERS, FramePlanes, WritePlan, Writer
from ..metrics import (
    Metric,
    MetricContext,
    Reference,
    evaluate_metrics,
    fit_notes,
    get_metric,
    is_not_dark,
    measured_references,
    on_reference_kinds,
)
from .dark import dark_signals
from .plan import RenderPlan
from .truth import RoiTruth

__all__ = ["MARKER", "OUTPUT", "ManifestWriter"]

#: The file that marks a folder as a render.
MARKER = "run.json"
#: A render folder, as an earlier one is recognised (replaced without ``--overwrite``): the
#: records, the formats' outputs (each writer's file, or folder of ``folder_files``), and the
#: page ``flickervideo report`` adds.
OUTPUT = OutputKind(
    name="render",
    marker=MARKER,
    kind="flickervideo render",
    files=(
        r"rois\.json",
        r"groundtruth\.csv",
        *(re.escape(c.output) for c in WRITERS.values() if not c.output.endswith("/")),
        r"report\.html",
    ),
    folders={
        c.output.removesuffix("/"): c.folder_files
        for c in WRITERS.values()
        if c.output.endswith("/")
    },
)


class ManifestWriter(Writer):
    """Write the render's records when it closes.

    Parameters
    ----------
    plan : RenderPlan
    truth : RoiTruth
    formats : sequence of str
        The formats written.
    command : list of str, optional
        The command line recorded.
    metrics : sequence of Metric
        Metrics of the ground truth beside FMI, FDI and MMP.
    threads : int
        The threads the render ran on, recorded.
    """

    format = "manifest"
    output = "run.json"
    record_key = "run.json"

    def __init__(
        self,
        plan: RenderPlan,
        truth: RoiTruth,
        formats: Sequence[str],
        command: list[str] | None = None,
        metrics: Sequence[Metric] = (),
        *,
        threads: int = 1,
    ) -> None:
        self.plan = plan
        self.threads = threads
        self.metrics = tuple(metrics)
        self.truth = truth
        self.formats = tuple(formats)
        self.command = command
        cam = plan.scene.camera
        self.series = np.zeros((cam.frames, len(truth.names), plan.imaging.truth_columns))

    def open(self, plan: WritePlan) -> None:  # noqa: D102
        self._write_plan = plan

    def write(self, k: int, planes: FramePlanes) -> None:  # noqa: D102
        if planes.truth is not None:
            self.series[k] = planes.truth

    def abort(self) -> None:
        """Nothing to undo: nothing is written before :meth:`close`."""

    def close(self) -> None:
        """Write ``rois.json``, ``run.json`` and ``groundtruth.csv``."""
        folder = self._write_plan.folder
        scene = self.plan.scene
        # the scene's changes (a shortened render's measurement settings) and the ROIs whose
        # stretch crosses a schedule's segments travel to measure, which repeats them
        notes = {"notes": self.notes} if self.notes else {}
        write_json(
            folder / "rois.json",
            {
                "rois": [r.to_dict() for r in scene.rois],
                **scene.measure.model_dump(),
                "source": "flickervideo render",
                "scene": scene.name,
                **notes,
            },
        )
        write_json(folder / MARKER, self.record())
        self._write_series(folder / "groundtruth.csv")

    def record(self) -> dict[str, Any]:
        """The content of ``run.json``."""
        scene, plan, imaging = self.plan.scene, self.plan, self.plan.imaging
        outputs: dict[str, Any] = {"formats": list(self.formats)}
        for fmt, cls in WRITERS.items():
            outputs |= cls.record_entries(self._write_plan, written=fmt in self.formats)
        rois, fit = self.truth_entries()
        return {
            "kind": "flickervideo render",
            "scene": scene.resolved,
            "scene_file": None if scene.path is None else str(scene.path),
            "seed": scene.seed,
            "timing": self._timing(),
            "signal_unit": imaging.signal_unit,
            "outputs": outputs,
            "sources": list(plan.names),
            "ground_truth": {
                "start_frame": scene.measure.start_frame,
                "rois": rois,
                "series": imaging.truth_series,
            },
            "notes": [*self.notes, *fit],
            "threads": self.threads,
            **provenance(command=self.command),
            **imaging.record(),
        }

    @property
    def notes(self) -> list[str]:
        """What a reader of the record must know: the scene's changes, the ROIs' frequencies."""
        entries = self.truth.entries
        freq = [entries[n]["frequency_note"] for n in self.truth.names]
        return [*self.plan.scene.notes, *(n for n in freq if n)]

    def _timing(self) -> dict[str, Any]:
        cam = self.plan.scene.camera
        return {
            "fps": cam.fps,
            "frames": cam.frames,
            "exposure_ms": cam.exposure_ms,
            "exposures_ms": list(cam.exposures_ms),
            "offsets_ms": list(cam.offsets_ms),
            "line_time_us": cam.line_time_us,
            "readout_ms": cam.readout_ms,
            "start_ms": cam.start_ms,
            "window": "row r of frame k, exposure e: [start + k/fps + r*line_time + offset_e, "
            "... + exposure_e]",
        }

    def truth_entries(self) -> tuple[list[dict[str, Any]], list[str]]:
        """Each ROI's ground truth, and the notes on its references (:func:`fit_notes`)."""
        scene = self.plan.scene
        start = scene.measure.start_frame
        means = self.series[start:].mean(axis=0)  # (n_roi, E), as the segment mean is taken
        out = []
        for j, name in enumerate(self.truth.names):
            t = self.truth.entries[name]
            out.append(
                {
                    "name": name,
                    "light": t["main_source"],
                    "light_share": t["main_source_share"],
                    "fundamental_hz": t["fundamental_hz"],
                    "apparent_frequency_hz": t["apparent_frequency_hz"],
                    **self.plan.imaging.truth_stats(
                        self.series[start:, j, :],
                        mean=means[j],
                        long_run=t["light_long_run_mean"],
                    ),
                }
            )
        return out, self._add_metrics(out)

    def _add_metrics(self, entries: list[dict[str, Any]]) -> list[str]:
        """The metrics of the exact series, from the registry, with the scene's measure defaults.

        FMI always; FDI with an off reference (null where it is no off level, by the light
        model's facts recorded beside it: ``x_dark``, ``light_steady``, ``x_ref_off_not_dark``;
        ``fdi_note`` says why); MMP with the on reference (or the segment mean), named by
        ``x_ref_on_kind`` (``mmp_note`` when it is far from the series' mean); and the render's
        extra metrics by output name. Returns the notes on the references for the whole render.
        """
        m = self.plan.scene.measure
        names = self.truth.names
        series = self.series[:, :, 0]
        refs = measured_references(series, m, lambda roi: [names.index(roi)] * len(names))
        off, on = refs.off, refs.on
        x = series[m.start_frame :]
        dark, steady = self._dark_facts()
        not_dark = None if off is None else is_not_dark(off.values, x_dark=dark,
                                                        threshold=m.threshold)  # fmt: skip
        ctx = MetricContext(
            x_ref_off=None if off is None else off.values,
            x_ref_on={on.kind: on.values},
            fps=self.plan.scene.camera.fps,
            exposure_ms=self.plan.scene.camera.exposure_ms,
            threshold=m.threshold,
            delta=m.delta,
            x_ref_off_not_dark=not_dark,
            light_steady=steady,
        )
        builtin = [get_metric(n) for n in ("fmi", "fdi", "mmp")]
        values = evaluate_metrics(builtin + list(self.metrics), x, ctx)
        kinds = on_reference_kinds(on, **self._light_levels(on))
        fit = fit_notes(x, names, off=off, on=on, threshold=m.threshold, delta=m.delta,
                        kinds=kinds, not_dark=not_dark, steady=steady)  # fmt: skip
        for j, e in enumerate(entries):
            e["fmi"] = float(values["fmi"][j])
            e["x_dark"], e["light_steady"] = float(dark[j]), bool(steady[j])
            if off is not None and not_dark is not None:
                e["x_ref_off"] = float(off.values[j])
                e["x_ref_off_not_dark"] = bool(not_dark[j])
                fdi = float(values["fdi"][j])
                e["fdi"] = fdi if math.isfinite(fdi) else None  # JSON: null, never NaN
                e["fdi_note"] = fit.fdi[j]
            e["x_ref_on"] = float(on.values[j])
            e["x_ref_on_kind"] = kinds[j]
            e["mmp"] = float(values[f"mmp_{on.kind}"][j])
            e["mmp_note"] = fit.mmp[j]
            for key, v in values.items():
                if key not in ("fmi", "fdi", f"mmp_{on.kind}"):
                    e[key] = v[j].item()
        return fit.notes

    def _dark_facts(self) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.bool_]]:
        """(n_roi,) x_dark and light_steady of each ROI, for FDI's off-level rule.

        x_dark is the ROI's exact signal with every light at its lowest level, in the unit of
        the first exposure's series (:func:`~flickervideo.render.dark.dark_signals`);
        ``light_steady`` whether the ROI's main light is steady
        (:func:`~flickervideo.metrics.off_level_cases`).
        """
        entries = self.truth.entries
        steady = np.array([entries[n]["light_steady"] for n in self.truth.names], dtype=bool)
        return dark_signals(self.plan, self.truth), steady

    def _light_levels(self, on: Reference) -> dict[str, list[float]]:
        """Each ROI's watched light at its on level and time average, as the on patch records it.

        Exposure x the light's maximum (mean) x the first exposure's sensitivity x the patch
        ROI's weight of its own light (1 in au for a patch inside its light; electrons per au
        in a physical scene): what the patch holds when it is lit at that level
        (:func:`~flickervideo.metrics.on_reference_kinds`). Empty without a patch.
        """
        patch = self.plan.scene.measure.reference_on_roi
        if on.kind != "roi" or patch is None:
            return {}
        scene, entries = self.plan.scene, self.truth.entries
        scale = (
            scene.camera.exposure_ms * scene.sensitivities[0] * entries[patch]["main_source_share"]
        )
        lights = [self.plan.sources[self.plan.names.index(entries[n]["main_source"])]
                  for n in self.truth.names]  # fmt: skip
        return {
            "on_level": [scale * float(light.maximum()) for light in lights],
            "dc_equivalent": [scale * float(light.mean()) for light in lights],
        }

    def _write_series(self, path: Any) -> None:
        names, series = self.truth.names, self.series
        labels = self.plan.imaging.truth_labels(names)
        with open(path, "w", newline="", encoding="utf-8") as fh:
            wr = csv.writer(fh)
            wr.writerow(["frame", *labels])
            for k in range(series.shape[0]):
                wr.writerow([k, *(repr(float(v)) for v in series[k].reshape(-1))])

    @property
    def roi_series(self) -> npt.NDArray[np.float64]:
        """(F, n_roi) exact ROI means of the first exposure."""
        return self.series[:, :, 0]

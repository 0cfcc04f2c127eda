"""The figures of ``acts-hough show``, in the report's style (PNG: looked at, not printed)."""

from __future__ import annotations

import numpy as np

from acts_hough import figure_style as F
from acts_hough.show.scene import DUPLICATE, FAKE, TRUE, EventScene, PeakDetail

#: marker of each peak label; filled when the classifier kept the peak, open when it rejected it
PEAK_STYLE = {TRUE: ("o", "#2a8a3a", "true"), DUPLICATE: ("s", "#d48a00", "duplicate"),
              FAKE: ("X", "#c0282d", "fake")}


def _pooled_plane(scene: EventScene, phi_range, qpt_range):
    """The plane cropped to the range drawn, its phi bins max-pooled to the pixels there
    are (a maximum stays visible): (counts, phi and q/pT of the pixel centres, pool)."""
    qe = scene.seeder.qpt_edges
    n_phi = scene.plane.shape[1]
    pe = np.linspace(-np.pi, np.pi, n_phi + 1)
    j0, j1 = max(np.searchsorted(pe, phi_range[0]) - 1, 0), min(np.searchsorted(pe, phi_range[1]) + 1, n_phi)
    i0, i1 = max(np.searchsorted(qe, qpt_range[0]) - 1, 0), min(np.searchsorted(qe, qpt_range[1]) + 1, len(qe) - 1)
    block = scene.plane[i0:i1, j0:j1]
    pool = max(1, int(np.ceil(block.shape[1] / 1600)))
    n_cols = block.shape[1] // pool * pool
    pooled = block[:, :n_cols].reshape(block.shape[0], -1, pool).max(axis=2) if pool > 1 else block
    phi_c = pe[j0 : j0 + n_cols : pool] + 0.5 * pool * (pe[1] - pe[0])
    qpt_c = 0.5 * (qe[i0:i1] + qe[i0 + 1 : i1 + 1])
    return pooled, phi_c, qpt_c, pool


def plane_figure(scene: EventScene, path, phi_range=None, qpt_range=None):
    """The (q/pT, phi) layer-count plane of the scene's slice, its peaks and the truth."""
    F.style()
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap
    from matplotlib.image import NonUniformImage

    res = scene.result
    qe = scene.seeder.qpt_edges
    phi_range = phi_range or (-np.pi, np.pi)
    qpt_range = qpt_range or (qe[0], qe[-1])
    pooled, phi_c, qpt_c, pool = _pooled_plane(scene, phi_range, qpt_range)
    fig, ax = plt.subplots(figsize=(11, 6.5))
    top = max(int(scene.plane.max()), 1)
    cmap = ListedColormap(plt.get_cmap("viridis")(np.linspace(0.0, 1.0, top))).with_extremes(bad="white")
    image = NonUniformImage(ax, interpolation="nearest", cmap=cmap, extent=(phi_c[0], phi_c[-1], qpt_c[0], qpt_c[-1]))
    image.set_data(phi_c, qpt_c, np.ma.masked_equal(pooled.astype(float), 0))
    image.set_clim(0.5, top + 0.5)
    ax.add_image(image)
    cb = fig.colorbar(image, ax=ax, pad=0.01, ticks=range(1, top + 1))
    cb.set_label("layers in the bin" + (f" (max of {pool} phi bins per column)" if pool > 1 else ""))
    p = res.peaks
    k = scene.peaks
    in_view = ((p.phi[k] >= phi_range[0]) & (p.phi[k] <= phi_range[1]) & (p.qpt[k] >= qpt_range[0])
               & (p.qpt[k] <= qpt_range[1])).sum()
    size = 46 if in_view < 150 else 16  # a busy slice's overview: smaller markers
    for cat, (marker, color, name) in PEAK_STYLE.items():
        for kept, fill in ((True, color), (False, "none")):
            sel = k[(scene.category == cat) & (p.kept[k] == kept)]
            if len(sel):
                ax.scatter(p.phi[sel], p.qpt[sel], s=size, marker=marker, facecolors=fill, edgecolors=color,
                           linewidths=1.3, label=f"{name} peak{'' if kept else ', rejected'} ({len(sel)})",
                           zorder=3)
    if len(scene.truth_qpt):
        ax.scatter(scene.truth_phi, scene.truth_qpt, s=2 * size, marker="+", color="black", linewidths=1.2,
                   label=f"reconstructable particle ({len(scene.truth_qpt)})", zorder=4)
    ax.set_xlim(*phi_range)
    ax.set_ylim(*qpt_range)
    ax.set_xlabel(r"$\phi_0$ [rad]")
    ax.set_ylabel(r"$q/p_\mathrm{T}$ [e/GeV]")
    lo, hi = scene.input.config.slices.eta_range(scene.slice)
    c = scene.counts()
    ax.set_title(f"{scene.input.label}: slice {scene.slice} ({lo:+.2f} < eta < {hi:+.2f}), "
                 f"{c['peaks']} peaks", fontsize=11, loc="left")
    ax.legend(loc="upper right", fontsize=9, frameon=True, framealpha=0.85)
    fig.tight_layout()
    return F.save(fig, path, pdf=False)  # looked at, not printed


def peak_figure(scene: EventScene, detail: PeakDetail, path):
    """r-z and x-y views of one peak's points: the seed, what the cleaning removed, the rest."""
    F.style()
    import matplotlib.pyplot as plt

    pts = scene.input.points
    fig, (az, axy) = plt.subplots(1, 2, figsize=(12, 5.2))
    rows, removed = detail.rows, detail.removed
    in_seed = np.isin(rows, detail.seed_rows)
    groups = ((~removed & ~in_seed, "o", "#7f7f7f", "kept by the cleaning, not chosen (one per layer)"),
              (removed, "x", "#c0282d", "removed by the cot(theta) cleaning"),
              (in_seed, "o", "#1f4e9c", "seed"))
    for sel, marker, color, label in groups:
        if sel.any():
            r = rows[sel]
            for ax, x, y in ((az, pts.z[r], pts.r[r]), (axy, pts.x[r], pts.y[r])):
                ax.scatter(x, y, marker=marker, color=color, s=40, label=f"{label} ({int(sel.sum())})", zorder=3)
    if len(detail.seed_rows):
        s = detail.seed_rows
        az.plot(pts.z[s], pts.r[s], "-", color="#1f4e9c", lw=0.8, zorder=2)
        axy.plot(pts.x[s], pts.y[s], "-", color="#1f4e9c", lw=0.8, zorder=2)
    _truth_labels(az, pts, rows, detail.particle)
    return _finish_views(fig, az, axy, detail.title, path)


def _truth_labels(ax, pts, rows, particle):
    """Each point's truth particle as a small number (0: noise or another event)."""
    if not np.any(particle):
        return
    ids, inverse = np.unique(particle, return_inverse=True)
    for r, k in zip(rows, inverse, strict=True):
        ax.annotate(str(k) if ids[k] else "-", (pts.z[r], pts.r[r]), fontsize=6, xytext=(3, 3),
                    textcoords="offset points", color="#555555")


def particle_figure(scene: EventScene, particle_id, rows, path):
    """A missed particle's points in r-z and x-y, and which could belong to the slice."""
    F.style()
    import matplotlib.pyplot as plt

    from acts_hough.show.scene import slice_eta_of_points

    pts = scene.input.points
    fig, (az, axy) = plt.subplots(1, 2, figsize=(12, 5.2))
    ok = slice_eta_of_points(scene, rows) if len(rows) else np.zeros(0, bool)
    for sel, color, label in ((ok, "#1f4e9c", f"in slice {scene.slice}'s eta range"),
                              (~ok, "#7f7f7f", "outside it")):
        if sel.any():
            r = rows[sel]
            az.scatter(pts.z[r], pts.r[r], color=color, s=40, label=f"{label} ({int(sel.sum())})")
            axy.scatter(pts.x[r], pts.y[r], color=color, s=40)
    parts = scene.input.particles
    i = int(np.flatnonzero(np.asarray(parts.particle_id, np.uint64) == np.uint64(particle_id))[0])
    title = (f"missed particle {particle_id}: pT {parts.pt[i]:.2f} GeV, eta {parts.eta[i]:+.2f}, "
             f"phi {parts.phi[i]:+.3f}, vz {parts.vz[i]:+.1f} mm, {len(rows)} points")
    return _finish_views(fig, az, axy, title, path)


def _finish_views(fig, az, axy, title, path):
    """Axis titles, legend and title of an r-z / x-y pair; saved."""
    az.set_xlabel("z [mm]")
    az.set_ylabel("r [mm]")
    axy.set_xlabel("x [mm]")
    axy.set_ylabel("y [mm]")
    axy.set_aspect("equal", adjustable="datalim")
    az.legend(loc="best", fontsize=8)
    fig.suptitle(title, fontsize=11, x=0.01, ha="left")
    fig.tight_layout()
    return F.save(fig, path, pdf=False)  # looked at, not printed


def gallery_figure(scene: EventScene, path, per_group: int = 8):
    """32x32 windows of true and fake peaks, kept and rejected, with their scores."""
    F.style()
    import matplotlib.pyplot as plt

    groups = gallery_groups(scene, per_group)
    rows = [(name, idx) for name, idx in groups.items() if len(idx)]
    n_rows = max(len(rows), 1)
    fig, axes = plt.subplots(n_rows, per_group, figsize=(1.6 * per_group, 1.9 * n_rows), squeeze=False)
    win = scene.result.windows
    where = {int(p): i for i, p in enumerate(win.peak)}
    top = max(float(win.images.max()) if len(win) else 1.0, 1.0)
    p = scene.result.peaks
    for r, (name, idx) in enumerate(rows):
        for c in range(per_group):
            ax = axes[r, c]
            ax.set_xticks([])
            ax.set_yticks([])
            ax.minorticks_off()
            if c >= len(idx):
                ax.axis("off")
                continue
            k = int(idx[c])
            ax.imshow(win.images[where[k]], origin="lower", cmap="viridis", vmin=0, vmax=top,
                      interpolation="nearest")
            ax.set_title(f"{p.score[k]:.2f} | {p.n_layers[k]} lay", fontsize=8)
            if c == 0:
                ax.set_ylabel(name, fontsize=8)
    fig.suptitle(f"{scene.input.label}: windows (rows q/pT, columns phi), score | layers",
                 fontsize=10, x=0.01, ha="left")
    fig.tight_layout()
    return F.save(fig, path, pdf=False)  # looked at, not printed


def gallery_groups(scene: EventScene, per_group: int = 8) -> dict:
    """Peaks of the event by (truth, classifier decision): kept ones surest first,
    rejected ones clearest first, then by most layers."""
    p = scene.result.peaks
    with_window = np.zeros(len(p), bool)
    with_window[scene.result.windows.peak] = True
    fake = scene.peak_particle == 0
    out = {}
    classified = scene.seeder.classifier is not None
    for truth_name, is_fake in (("true", False), ("fake", True)):
        for kept in ((True, False) if classified else (True,)):
            sel = np.flatnonzero(with_window & (fake == is_fake) & (p.kept == kept))
            # kept: the surest first; rejected: the clearest rejections first; ties: most layers
            score = -p.score[sel] if kept else p.score[sel]
            sel = sel[np.lexsort((-p.n_layers[sel].astype(int), score))]
            name = truth_name + ((", kept" if kept else ", rejected") if classified else "")
            out[name] = sel[:per_group]
    return out


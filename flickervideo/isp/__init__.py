"""The image-processing stage: raw exposures to linear planes and display frames.

Contract: functions of arrays and small frozen parameter objects, after the sensor stage; no
physics of light, no files.

- :func:`alpha_merge` (:mod:`~flickervideo.isp.merge`): the HDR merge, longest exposure first;
- :func:`demosaic` (:mod:`~flickervideo.isp.demosaic`): every CFA kind at full resolution;
- :func:`luminance_plane`, :func:`rec709_luma` (:mod:`~flickervideo.isp.luminance`);
- :func:`d65_gains`, :func:`balance` (:mod:`~flickervideo.isp.white_balance`);
- :func:`tonemap`, :func:`tonemap_codes` (:mod:`~flickervideo.isp.tonemap`);
- :func:`to_display`, :func:`from_display` (:mod:`~flickervideo.isp.display`): transfer curves
  and code values;
- :func:`isp_planes`, :func:`tonemapped_codes` (:mod:`~flickervideo.isp.pipeline`): the steps of
  one frame in order.
"""

from .demosaic import demosaic
from .display import TRANSFERS, check_transfer, from_display, to_display
from .luminance import REC709_WEIGHTS, luminance_plane, rec709_luma
from .merge import alpha, alpha_merge, check_merge, paper_merge
from .pipeline import KIND_CHANNELS, MergeLevels, ToneMapping, isp_planes, tonemapped_codes
from .tonemap import TONEMAPS, tonemap, tonemap_codes
from .white_balance import balance, d65_gains

__all__ = [
    "KIND_CHANNELS",
    "REC709_WEIGHTS",
    "TONEMAPS",
    "TRANSFERS",
    "MergeLevels",
    "ToneMapping",
    "alpha",
    "alpha_merge",
    "balance",
    "check_merge",
    "check_transfer",
    "d65_gains",
    "demosaic",
    "from_display",
    "isp_planes",
    "luminance_plane",
    "paper_merge",
    "rec709_luma",
    "to_display",
    "tonemap",
    "tonemap_codes",
    "tonemapped_codes",
]

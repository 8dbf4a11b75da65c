"""Bag writing choices users see (``ride --bag-compression``, the recorder's
``chunk_compression``), in a module light enough for the CLI's option parsers.
"""

#: How :class:`afv_data.bags.BagWriter` stores MCAP chunks ('none': as they are).
CHUNK_COMPRESSIONS = ('zstd', 'none')
DEFAULT_CHUNK_COMPRESSION = 'zstd'

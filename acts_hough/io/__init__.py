"""Event data in and out: the event tables (ColliderML's Parquet layout, ``schema``),
their reader (``parquet``) and writer (``writer``), ColliderML's event-display JSON
(``event_display``), the shards a run works on (``shards``), the chain's dataset
folder (``dataset``), ColliderML's hits as space points (``events``, ``strips``,
``colliderml``) and toy shards (``synthetic``)."""

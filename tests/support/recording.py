"""Reading a Rerun recording back in the tests: an entity's component columns, from the file."""


def entity_columns(chunks, entity: str) -> dict[str, list]:
    """Column name -> values of every chunk of ``entity``, static chunks included."""
    out: dict[str, list] = {}
    for chunk in chunks:
        if chunk.entity_path == entity:
            batch = chunk.to_record_batch()
            for name in batch.schema.names:
                out.setdefault(name, []).extend(batch.column(name).to_pylist())
    return out

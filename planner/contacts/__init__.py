"""Contacts: where the hand really touches the object (`finder`), the kind and extent of
each contact region (`region`), and the exact surface geometry behind them (`geometry`)."""

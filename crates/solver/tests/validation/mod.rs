mod common;
mod integrate;
mod lsd;

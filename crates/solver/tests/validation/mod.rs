mod common;
mod integrate;
mod lsd;
mod stability;
mod walls;

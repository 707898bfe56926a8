mod common;
mod hertz;
mod inject;
mod integrate;
mod lsd;
mod rolling;
mod stability;
mod walls;
